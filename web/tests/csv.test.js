// The shared CSV vectors (tests/vectors/csv/*.json): the editor splits each text as the Python reader
// does (tests/test_csv_vectors.py runs the same files against converter/mms/csvtext.py).
import assert from 'node:assert/strict';
import { readdirSync, readFileSync } from 'node:fs';
import { test } from 'node:test';
import { detectDelimiter, parseCsv, serializeCsv } from '../src/editor/csv.js';

const DIR = new URL('../../tests/vectors/csv/', import.meta.url);
const vectors = readdirSync(DIR).filter((f) => f.endsWith('.json')).sort();

test('there are vectors', () => assert.ok(vectors.length >= 15));

for (const file of vectors) {
  const v = JSON.parse(readFileSync(new URL(file, DIR), 'utf8'));
  test(`vector ${file}: ${v.description}`, () => {
    const got = parseCsv(v.text);
    assert.equal(detectDelimiter(v.text), v.delimiter);
    assert.equal(got.delimiter, v.delimiter);
    assert.deepEqual(got.header, v.header);
    // The editor keeps cells as typed (for editing); what they mean is the trimmed text.
    assert.deepEqual(got.rows.map((r) => r.map((c) => c.trim())), v.rows);
    assert.deepEqual(got.lines, v.lines);
    assert.equal(got.headerLine, v.header_line);
  });
}

test('serialising quotes what needs quotes and reads back the same cells', () => {
  const model = { delimiter: ';', header: ['maingloss', 'duration'], rows: [['A;B', '0,5'], ['say "hi"\nthere', '1']] };
  const text = serializeCsv(model);
  assert.equal(text, 'maingloss;duration\n"A;B";0,5\n"say ""hi""\nthere";1\n');
  const back = parseCsv(text);
  assert.deepEqual([back.delimiter, back.header, back.rows], [';', model.header, model.rows]);
});

test('an empty text has no header and no rows', () => {
  assert.deepEqual(parseCsv(''), { delimiter: ',', header: [], rows: [], lines: [], headerLine: 1 });
  assert.equal(parseCsv(',,,\n;;\n').header.length, 0);
});
