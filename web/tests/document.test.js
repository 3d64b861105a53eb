// The edited MMS: text and table kept in sync, columns by canonical name (aliases from the schema).
import assert from 'node:assert/strict';
import { test } from 'node:test';
import SCHEMA from '../src/generated/schema.js';
import { canonical, MmsDocument } from '../src/editor/document.js';

test('canonical names: trimmed, lower case, aliases resolved as the schema says', () => {
  assert.equal(canonical(' MainGloss '), 'maingloss');
  for (const [alias, name] of Object.entries(SCHEMA.aliases)) assert.equal(canonical(alias.toUpperCase()), name);
  assert.equal(canonical('domgloss'), 'domarm');
});

test('cells by column name, through aliases', () => {
  const doc = new MmsDocument('maingloss;DomGloss\nINDEX;NICHT\n');
  assert.equal(doc.model.delimiter, ';');
  assert.equal(doc.column('domarm'), 1);
  assert.equal(doc.get(0, 'domarm'), 'NICHT');
  assert.equal(doc.get(0, 'duration'), '');
  assert.equal(doc.column('duration'), -1);
});

test('edits write the text back, keeping the separator, and say where they came from', () => {
  const doc = new MmsDocument('maingloss;duration\nINDEX;0,5\n');
  const sources = [];
  doc.addEventListener('change', (e) => sources.push(e.detail.source));
  doc.setCell(0, 1, '0,7');
  doc.setValues(0, { headrotx: 0.1, headroty: 0, headrotz: 0 });
  doc.insertRow(1, { maingloss: 'NICHT' });
  assert.equal(doc.text, 'maingloss;duration;headrotx;headroty;headrotz\nINDEX;0,7;0.1;0;0\nNICHT;;;;\n');
  doc.deleteRow(0);
  assert.deepEqual(doc.rows, [['NICHT', '', '', '', '']]);
  assert.deepEqual(sources, ['table', 'tuning', 'insert', 'delete']);
});

test('an edit of several rows is one change, made whole before anyone hears of it', () => {
  const doc = new MmsDocument('maingloss,brows\nINDEX,\nNICHT,\nINDEX,\n');
  const seen = [];
  doc.addEventListener('change', () => seen.push(doc.text));
  doc.setRowsValues([[0, { brows: 'raise' }], [1, { brows: 'raise', head: 'nod' }]]);
  assert.deepEqual(seen, ['maingloss,brows,head\nINDEX,raise,\nNICHT,raise,nod\nINDEX,,\n']);
});

test('setText replaces the table; an empty document has no header and inserts nothing', () => {
  const doc = new MmsDocument();
  assert.deepEqual(doc.header, []);
  doc.insertRow(0, {});
  assert.deepEqual(doc.rows, []);
  doc.setText('maingloss\nA\n');
  assert.deepEqual([doc.header, doc.rows], [['maingloss'], [['A']]]);
});
