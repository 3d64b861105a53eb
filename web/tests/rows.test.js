// Which rows play when, which boundaries playback crosses, and which rows a caption shows.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { captionRows, crossings, isMainRow, rowsAt } from '../src/player/rows.js';

const ROWS = [
  { row: 1, gloss: 'INDEX', start: 0, end: 0.5, part_of: null, caption: 'INDEX' },
  { row: 2, gloss: '<HOLD>', start: 0.5, end: 1, hold: true, part_of: null, caption: null },
  { row: 3, gloss: 'A+B', start: 1, end: 1.4, part_of: 3, caption: 'A+B' },
  { row: 3, gloss: 'A+B', start: 1.4, end: 2, part_of: 3, caption: 'A+B' },
];

test('main rows are those without part_of', () => {
  assert.deepEqual(ROWS.filter(isMainRow).map((r) => r.row), [1, 2]);
  assert.ok(isMainRow({ row: 9 }));
});

test('rowsAt: [start, end), the last row also at and past its end', () => {
  assert.deepEqual(rowsAt(ROWS, 0).map((r) => r.row), [1]);
  assert.deepEqual(rowsAt(ROWS, 0.5).map((r) => r.row), [2]);
  assert.deepEqual(rowsAt(ROWS, 2).map((r) => r.start), [1.4]);
  assert.deepEqual(rowsAt(ROWS, 2.5).map((r) => r.start), [1.4]);
  assert.deepEqual(rowsAt(ROWS, -1), []);
  assert.deepEqual(rowsAt([], 0), []);
});

test('captions show what the server captioned: no holds, no empty caption', () => {
  assert.deepEqual(captionRows(ROWS).map((r) => r.row), [1, 3, 3]);
  assert.deepEqual(captionRows(rowsAt(ROWS, 0.7)), []);
  assert.deepEqual(captionRows([{ row: 1, gloss: 'X', start: 0, end: 1, caption: '' }]), []);
});

test('crossings: in time order, a row end before the next start; inclusive counts a boundary at a', () => {
  const names = (evs) => evs.map((e) => `${e.type}:${e.detail.row}@${e.time}`);
  assert.deepEqual(names(crossings(ROWS, 0.2, 1)), ['glossend:1@0.5', 'glossstart:2@0.5', 'glossend:2@1', 'glossstart:3@1']);
  assert.deepEqual(names(crossings(ROWS, 0, 0.4, true)), ['glossstart:1@0']);
  assert.deepEqual(names(crossings(ROWS, 0, 0.4, false)), []);
});
