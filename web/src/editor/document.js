// The MMS being edited: its CSV text and the same rows as a table, kept in sync. Emits 'change'
// {source: 'text' | 'table' | 'tuning' | 'load' | 'insert' | 'delete'}.
import SCHEMA from '../generated/schema.js';
import { parseCsv, serializeCsv } from './csv.js';

/** Header text -> canonical column name (trimmed, lower case, aliases resolved), as converter/mms/columns.py. */
export const canonical = (name) => {
  const n = String(name).replace(/^\uFEFF/, '').trim().toLowerCase();
  return SCHEMA.aliases[n] || n;
};

export class MmsDocument extends EventTarget {
  constructor(text = '') {
    super();
    this.text = '';
    this.model = parseCsv('');
    this.setText(text, 'load', { silent: true });
  }

  setText(text, source = 'text', { silent = false } = {}) {
    this.text = String(text ?? '');
    this.model = parseCsv(this.text);
    if (!silent) this._changed(source);
  }

  get header() { return this.model.header; }
  get rows() { return this.model.rows; }

  /** Index of a column by name (case-insensitive; domgloss = domarm), -1 if absent. */
  column(name) {
    const want = canonical(name);
    return this.model.header.findIndex((h) => canonical(h) === want);
  }

  get(row, name) {
    const c = this.column(name);
    return c < 0 ? '' : (this.model.rows[row]?.[c] ?? '');
  }

  setCell(row, col, value, source = 'table') {
    if (!this.model.rows[row]) return;
    this.model.rows[row][col] = String(value);
    this._sync(source);
  }

  /** Sets several named cells of one row; missing columns are added (empty in the other rows). */
  setValues(row, values, source = 'tuning') {
    this.setRowsValues([[row, values]], source);
  }

  /** [[row, values], ...] as one change: an edit of a range of rows is one edit (one request), never
   * a change per row that the realiser would see half done. */
  setRowsValues(changes, source = 'tuning') {
    for (const [, values] of changes) this.ensureColumns(Object.keys(values));
    for (const [row, values] of changes) {
      for (const [name, v] of Object.entries(values)) this.model.rows[row][this.column(name)] = String(v);
    }
    this._sync(source);
  }

  ensureColumns(names) {
    for (const name of names) {
      if (this.column(name) >= 0) continue;
      this.model.header.push(name);
      for (const r of this.model.rows) r.push('');
    }
  }

  insertRow(index, values = {}, source = 'insert') {
    this.ensureColumns(Object.keys(values));
    const row = this.model.header.map(() => '');
    for (const [name, v] of Object.entries(values)) row[this.column(name)] = String(v);
    if (!this.model.header.length) return;
    this.model.rows.splice(index, 0, row);
    this._sync(source);
  }

  deleteRow(index, source = 'delete') {
    this.model.rows.splice(index, 1);
    this._sync(source);
  }

  _sync(source) {
    this.text = serializeCsv(this.model);
    this.model = parseCsv(this.text);
    this._changed(source);
  }

  _changed(source) { this.dispatchEvent(new CustomEvent('change', { detail: { source } })); }
}
