// The spreadsheet-like view of the MMS rows: one input per cell, diagnostics marked on row and cell.
import { diagText, el } from './dom.js';
import { INFLECTION_GROUPS } from './inflections.js';

/** The columns of the inflection group `column` belongs to ([] when none). */
function groupColumns(column) {
  const c = String(column || '').toLowerCase();
  return INFLECTION_GROUPS.find((g) => g.params.some((p) => p.column === c))?.params.map((p) => p.column) || [];
}

/** What decides the table's cells: the header and each row's cell count (a value change keeps it). */
const shapeOf = (header, rows) => `${rows.map((r) => r.length).join(',')}\u0000${header.join('\u0000')}`;

export class TableView extends EventTarget {
  constructor(container, doc) {
    super();
    this.doc = doc;
    this.container = container;
    this.selected = -1;
    this.table = el('table', { class: 'mms-table' });
    this.empty = el('p', { class: 'empty-note', text: 'No rows yet. Paste a CSV, open an example or insert a sign from the dictionary.' });
    container.append(this.table, this.empty);
    doc.addEventListener('change', (e) => { if (e.detail.source !== 'table') this.render(); });
    this.render();
  }

  render() {
    const { header, rows } = this.doc;
    if (this._patch(header, rows)) return;
    const headRow = el('tr', {}, el('th', { class: 'rownum', text: '#' }),
      header.map((h) => el('th', { text: h, title: h, dataset: { col: h } })), el('th', { class: 'actions' }));
    const body = rows.map((cells, r) => el('tr', { dataset: { row: String(r + 1) }, class: r === this.selected ? 'selected' : '' },
      el('td', { class: 'rownum', text: String(r + 1), onclick: () => this.select(r) }),
      cells.map((value, c) => el('td', { dataset: { col: header[c] } }, el('input', {
        value, spellcheck: false, 'aria-label': `row ${r + 1} ${header[c]}`,
        oninput: (e) => this.doc.setCell(r, c, e.target.value, 'table'),
        onfocus: () => this.select(r),
      }))),
      el('td', { class: 'actions' }, el('button', { class: 'icon-btn', title: 'Delete row', 'aria-label': `delete row ${r + 1}`,
        text: '×', onclick: () => this.doc.deleteRow(r) }))));
    this.table.replaceChildren(el('thead', {}, headRow), el('tbody', {}, body));
    this._shape = shapeOf(header, rows);
    this.empty.hidden = rows.length > 0 || header.length > 0;
    this.table.hidden = header.length === 0;
    this._mark();
  }

  /** The same columns and row count as drawn (e.g. a slider moved a value): only the inputs whose
   * value changed are set, instead of rebuilding every cell. False when the table must be rebuilt. */
  _patch(header, rows) {
    if (this._shape !== shapeOf(header, rows)) return false;
    const trs = this.table.tBodies[0]?.rows || [];
    rows.forEach((cells, r) => {
      const tds = trs[r].cells;
      cells.forEach((value, c) => {
        const input = tds[c + 1].firstChild;
        if (input.value !== value) input.value = value;
      });
    });
    return true;
  }

  select(r, { silent = false } = {}) {
    if (r === this.selected) return;
    this.selected = r;
    for (const tr of this.table.querySelectorAll('tbody tr')) tr.classList.toggle('selected', Number(tr.dataset.row) === r + 1);
    if (!silent) this.dispatchEvent(new CustomEvent('select', { detail: { index: r } }));
  }

  setDiagnostics(diags) { this.diags = diags; this._mark(); }

  _mark() {
    for (const n of this.table.querySelectorAll('.has-error, .has-warning')) {
      n.classList.remove('has-error', 'has-warning');
      if (n.tagName === 'TH') n.title = n.textContent; else n.removeAttribute('title');
    }
    const note = (node, d) => { node.title = node.title ? `${node.title}\n${diagText(d)}` : diagText(d); };
    for (const d of this.diags || []) {
      const cls = d.severity === 'warning' ? 'has-warning' : 'has-error';
      const group = d.code === 'partial-group' || d.code === 'incomplete-group' ? groupColumns(d.column) : [];
      const c = d.column ? this.doc.column(d.column) : -1;
      if (!d.row) {
        // File-level problems about a column mark its header; a group the header lacks columns of
        // marks the group's columns it has.
        const cols = group.length ? group.map((g) => this.doc.column(g)).filter((i) => i >= 0) : [c];
        for (const i of cols) {
          const th = i >= 0 ? this.table.querySelector(`thead th:nth-child(${i + 2})`) : null;
          if (th) { th.classList.add(cls); note(th, d); }
        }
        continue;
      }
      const tr = this.table.querySelector(`tbody tr[data-row="${Number(d.row)}"]`);
      if (!tr) continue;
      if (!tr.classList.contains('has-error')) tr.classList.add(cls);
      // A partly filled group marks every empty cell of the group, not only the first.
      const cells = group.length
        ? group.map((g) => this.doc.column(g)).filter((i) => i >= 0 && !String(this.doc.rows[d.row - 1]?.[i] ?? '').trim())
        : [c];
      for (const i of cells.length ? cells : [c]) {
        const td = i >= 0 ? tr.children[i + 1] : tr.children[0];
        if (!td.classList.contains('has-error')) td.classList.add(cls);
        note(td, d);
      }
    }
  }

  focusCell(row, column) {
    const c = column ? this.doc.column(column) : 0;
    const input = this.table.querySelector(`tbody tr[data-row="${Number(row)}"] td:nth-child(${Math.max(c, 0) + 2}) input`);
    input?.focus();
  }
}
