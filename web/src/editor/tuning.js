// Per-row inflection tuning: sliders for each group of the selected row, written back into the MMS;
// below them the non-manual controls (nonmanuals.js), for the selected row or a range of rows.
import { el } from './dom.js';
import { groupValues, INFLECTION_GROUPS } from './inflections.js';
import { NonmanualControls } from './nonmanuals.js';

export class TuningPanel {
  constructor(container, doc) {
    this.doc = doc;
    this.index = -1;
    this.title = el('div', { class: 'panel-title', text: 'Select a row to tune its inflections.' });
    this.body = el('div', { class: 'tuning-groups' });
    container.append(this.title, this.body);
    this.open = new Set(['domhandreloc']);
    this.nonmanual = new NonmanualControls(doc);
    doc.addEventListener('change', (e) => { if (e.detail.source !== 'tuning') this.render(); else this._refreshBadges(); });
  }

  setRow(index) { this.setRange(index, index); }

  /** Rows first..last (0-based): the inflection sliders tune the first, the non-manual controls all. */
  setRange(first, last) {
    this.index = first;
    this.nonmanual.first = first;
    this.nonmanual.last = last;
    this.render();
  }

  _filled(group) {
    return group.params.every((p) => this.doc.get(this.index, p.column).trim() !== '');
  }

  render() {
    const row = this.doc.rows[this.index];
    if (!row) {
      this.title.textContent = 'Select a row (in the table or the timeline) to tune its inflections.';
      this.body.replaceChildren();
      return;
    }
    this.title.textContent = `Row ${this.index + 1} · ${this.doc.get(this.index, 'maingloss') || '(no gloss)'}`;
    this.nonmanual.setRange(this.nonmanual.first, this.nonmanual.last);
    this.body.replaceChildren(...INFLECTION_GROUPS.map((g) => this._group(g)), this.nonmanual.element);
  }

  _group(group) {
    const filled = this._filled(group);
    const details = el('details', { class: `tgroup${filled ? ' on' : ''}`, dataset: { group: group.name }, open: this.open.has(group.name) });
    details.addEventListener('toggle', () => { if (details.open) this.open.add(group.name); else this.open.delete(group.name); });
    const reset = el('button', { class: 'link-btn', text: 'Reset', title: 'Remove this inflection from the row',
      onclick: (e) => { e.preventDefault(); this._reset(group); } });
    details.append(el('summary', {}, el('span', { class: 'tg-name', text: group.label }),
      el('span', { class: 'tg-badge', text: filled ? 'on' : 'off' }), reset));
    for (const p of group.params) details.append(this._slider(group, p));
    return details;
  }

  _slider(group, p) {
    const raw = this.doc.get(this.index, p.column).trim();
    const value = raw === '' || !Number.isFinite(Number(raw.replace(',', '.'))) ? p.identity : Number(raw.replace(',', '.'));
    const range = el('input', { type: 'range', min: String(p.min), max: String(p.max), step: String(p.step), value: String(value),
      dataset: { column: p.column }, 'aria-label': `${group.label} ${p.label} (${p.unit})` });
    const num = el('input', { type: 'number', class: 'tnum', step: String(p.step), value: String(value), 'aria-label': `${p.column} value` });
    const apply = (v) => {
      range.value = String(v);
      num.value = String(v);
      this._set(group, p, v);
    };
    range.addEventListener('input', () => apply(Number(range.value)));
    num.addEventListener('change', () => { if (Number.isFinite(Number(num.value))) apply(Number(num.value)); });
    range.addEventListener('dblclick', () => apply(p.identity));
    return el('label', { class: 'tparam' }, el('span', { class: 'tp-label', text: p.label }), range, num,
      el('span', { class: 'tp-unit', text: p.unit }));
  }

  /** A group is all-or-nothing per row: touching one slider fills the others (inflections.groupValues). */
  _set(group, p, v) {
    const values = groupValues(group, (column) => this.doc.get(this.index, column), p.column, +v.toFixed(4));
    this.doc.setValues(this.index, values, 'tuning');
  }

  _reset(group) {
    if (this.doc.rows[this.index] === undefined) return;
    const values = Object.fromEntries(group.params.filter((q) => this.doc.column(q.column) >= 0).map((q) => [q.column, '']));
    if (Object.keys(values).length) this.doc.setValues(this.index, values, 'tuning-reset');
  }

  _refreshBadges() {
    for (const g of INFLECTION_GROUPS) {
      const d = this.body.querySelector(`details[data-group="${g.name}"]`);
      if (!d) continue;
      const on = this._filled(g);
      d.classList.toggle('on', on);
      d.querySelector('.tg-badge').textContent = on ? 'on' : 'off';
    }
  }
}
