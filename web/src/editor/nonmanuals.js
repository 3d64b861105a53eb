// Non-manual controls of the Inflections tab: face, head, gaze and hips for a range of rows. The
// columns, values, bounds, defaults and conflicts come from converter/mms/nonmanual.py (through the
// generated MMS schema, web/src/generated/): the editor writes no rule of its own.
import { NONMANUAL_SCHEMA as SCHEMA } from '../generated/schema.js';
import { el } from './dom.js';

export const NONMANUAL_VERSION = SCHEMA.version;
const COLUMNS = SCHEMA.columns;
const QUALIFIERS = COLUMNS.filter((c) => c.kind === 'number' && c.of);

/** Every MMS column of the extension (a vector group contributes its x, y, z columns). */
export const NONMANUAL_COLUMNS = COLUMNS.flatMap((c) => (c.kind === 'vector' ? c.columns : [c.name]));

export class NonmanualControls {
  constructor(doc) {
    this.doc = doc;
    this.first = -1;
    this.last = -1;
    this.element = el('details', { class: 'tgroup nm', dataset: { group: 'nonmanual' }, open: true });
  }

  /** Rows first..last (0-based, inclusive) get what the controls set; the first one's values show. */
  setRange(first, last = first) {
    const n = this.doc.rows.length;
    this.first = Math.max(0, Math.min(first, last));
    this.last = Math.min(n - 1, Math.max(first, last));
    this.render();
  }

  get rows() {
    const out = [];
    for (let r = this.first; r <= this.last && r >= 0; r++) out.push(r);
    return out;
  }

  render() {
    const d = this.element;
    if (this.first < 0 || !this.doc.rows[this.first]) { d.replaceChildren(); return; }
    const count = this.last - this.first + 1;
    const from = this._rowInput('from', this.first);
    const to = this._rowInput('to', this.last);
    d.replaceChildren(
      el('summary', {}, el('span', { class: 'tg-name', text: `Non-manual (MMS extension ${NONMANUAL_VERSION})` }),
        el('span', { class: 'tg-badge', text: this._filled() ? 'on' : 'off' })),
      el('div', { class: 'nm-range' }, el('span', { text: count > 1 ? 'Rows' : 'Row' }), from, el('span', { text: '–' }), to,
        el('button', { class: 'link-btn', text: 'Clear', title: 'Remove every non-manual value from these rows',
          onclick: (e) => { e.preventDefault(); this._clear(); } })),
      ...COLUMNS.map((c) => this._control(c)),
    );
    d.classList.toggle('on', this._filled());
  }

  _rowInput(which, index) {
    const input = el('input', { type: 'number', class: 'tnum', min: '1', max: String(this.doc.rows.length), step: '1',
      value: String(index + 1), 'aria-label': `non-manual rows ${which}`, dataset: { range: which } });
    input.addEventListener('change', () => {
      const v = Math.round(Number(input.value)) - 1;
      if (!Number.isFinite(v)) return;
      if (which === 'from') this.setRange(v, Math.max(v, this.last));
      else this.setRange(Math.min(this.first, v), v);
    });
    return input;
  }

  _value(column) { return this.doc.get(this.first, column).trim(); }

  _mixed(column) { return this.rows.some((r) => this.doc.get(r, column).trim() !== this._value(column)); }

  _filled() { return NONMANUAL_COLUMNS.some((c) => this.rows.some((r) => this.doc.get(r, c).trim() !== '')); }

  _control(c) {
    const label = el('span', { class: 'tp-label', text: c.name, title: c.help });
    if (c.kind === 'choice') {
      const cur = this._value(c.name).toLowerCase();
      const select = el('select', { 'aria-label': c.name, dataset: { column: c.name } },
        el('option', { value: '', text: '—' }), ...c.values.map((v) => el('option', { value: v, text: v, selected: v === cur })));
      select.addEventListener('change', () => this._set(c.name, select.value));
      return el('label', { class: `nmrow${this._mixed(c.name) ? ' mixed' : ''}` }, label, select, el('span'));
    }
    if (c.kind === 'number') {
      const of = c.of ? this._value(c.of).toLowerCase() : null;
      const fallback = c.default && typeof c.default === 'object' ? c.default[of] : c.default;
      const input = this._number(c, c.name, fallback, Boolean(c.of) && !of);
      return el('label', { class: `nmrow${this._mixed(c.name) ? ' mixed' : ''}` }, label, input, el('span', { class: 'tp-unit', text: c.unit }));
    }
    const inputs = c.columns.map((col) => this._number(c, col, 0, false));
    return el('div', { class: `nmrow vector${c.columns.some((col) => this._mixed(col)) ? ' mixed' : ''}` }, label,
      el('span', { class: 'nm-xyz' }, ...inputs), el('span', { class: 'tp-unit', text: c.unit }));
  }

  _number(c, column, fallback, disabled) {
    const step = c.unit === 'cm' ? '0.5' : '0.05';
    const input = el('input', { type: 'number', class: 'tnum', min: String(c.min), max: String(c.max), step,
      value: this._value(column), placeholder: fallback === undefined || fallback === null ? '' : String(fallback),
      disabled, 'aria-label': column, dataset: { column }, title: c.help });
    input.addEventListener('change', () => this._set(column, input.value.trim()));
    return input;
  }

  /** One column on every row of the range, with what keeps each row valid: a vector's other axes
   * filled (0), a cleared choice's qualifiers cleared, and the cells it conflicts with emptied. */
  _set(column, value) {
    const changes = [];
    for (const r of this.rows) {
      const values = { [column]: value };
      const vector = COLUMNS.find((c) => c.kind === 'vector' && c.columns.includes(column));
      if (vector) {
        for (const other of vector.columns) {
          if (other === column) continue;
          const cur = this.doc.get(r, other).trim();
          values[other] = value === '' ? '' : (cur === '' ? '0' : cur);
        }
      }
      if (value === '') for (const q of QUALIFIERS) if (q.of === column) values[q.name] = '';
      if (value !== '') Object.assign(values, this._clearedByConflicts(r, column, value.toLowerCase()));
      changes.push([r, values]);
    }
    this.doc.setRowsValues(changes, 'tuning');
    this.render();
  }

  _clearedByConflicts(row, column, value) {
    const out = {};
    const matches = ([col, want], c, v) => col === c && (want === null || want === v);
    for (const [a, b] of SCHEMA.conflicts) {
      for (const [mine, theirs] of [[a, b], [b, a]]) {
        if (!matches(mine, column, value)) continue;
        const other = this.doc.get(row, theirs[0]).trim().toLowerCase();
        if (other !== '' && (theirs[1] === null || theirs[1] === other)) out[theirs[0]] = '';
      }
    }
    return out;
  }

  _clear() {
    const present = NONMANUAL_COLUMNS.filter((c) => this.doc.column(c) >= 0);
    this.doc.setRowsValues(this.rows.map((r) => [r, Object.fromEntries(present.map((c) => [c, '']))]), 'tuning-reset');
    this.render();
  }
}

/** Colour of a channel in the timeline's non-manual lane. */
export const CHANNEL_COLOURS = {
  emotion: '#ffd8a8', brows: '#d0bfff', eyes: '#a5d8ff', mouth: '#ffc9c9', head: '#b2f2bb', gaze: '#99e9f2', hips: '#e9ecef',
};
