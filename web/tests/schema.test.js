// The web reads the MMS format from the generated schema: groups, identities, bounds, cameras.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import SCHEMA from '../src/generated/schema.js';
import { groupValues, INFLECTION_GROUPS } from '../src/editor/inflections.js';
import { CAMERA_PRESETS, cameraLabel } from '../src/player/cameras.js';

test('every inflection group of the format has sliders for all its columns, inside its bounds', () => {
  assert.deepEqual(INFLECTION_GROUPS.map((g) => g.name), SCHEMA.inflection_groups.map((g) => g.name));
  for (const [k, g] of INFLECTION_GROUPS.entries()) {
    const spec = SCHEMA.inflection_groups[k].columns;
    assert.deepEqual(g.params.map((p) => p.column), spec.map((c) => c.column));
    for (const [i, p] of g.params.entries()) {
      assert.equal(p.identity, spec[i].identity);
      assert.ok(p.min >= spec[i].min && p.max <= spec[i].max && p.min < p.identity + 1e-9 && p.identity <= p.max, p.column);
    }
  }
});

test('the editor spans: hand paths ±30 cm, scales 0.2..2.5 around identity 1', () => {
  const hand = INFLECTION_GROUPS.find((g) => g.name === 'domhandreloc');
  const x = hand.params.find((p) => p.label === 'x');
  const sx = hand.params.find((p) => p.label === 'sx');
  assert.deepEqual([x.min, x.max, x.unit, x.identity], [-30, 30, 'cm', 0]);
  assert.deepEqual([sx.min, sx.max, sx.unit, sx.identity], [0.2, 2.5, '×', 1]);
});

test('touching one slider of an empty group fills the others with identity values', () => {
  const hand = INFLECTION_GROUPS.find((g) => g.name === 'domhandreloc');
  const empty = groupValues(hand, () => '', 'domhandrelocx', 5);
  assert.equal(Object.keys(empty).length, 9);
  assert.deepEqual([empty.domhandrelocx, empty.domhandrelocy, empty.domhandrelocsz], [5, 0, 1]);
  const cells = Object.fromEntries(hand.params.map((p) => [p.column, '2']));
  assert.deepEqual(groupValues(hand, (c) => cells[c], 'domhandrelocy', 3), { domhandrelocy: 3 });
  const partial = groupValues(hand, (c) => (c === 'domhandrelocz' ? ' 7 ' : ''), 'domhandrelocx', 1);
  assert.equal(partial.domhandrelocz, '7');
});

test('camera presets and labels come from the schema', () => {
  assert.deepEqual(CAMERA_PRESETS, SCHEMA.cameras.map((c) => c.name));
  assert.equal(cameraLabel('three-quarter'), 'Three-quarter');
  assert.equal(cameraLabel('unknown'), 'unknown');
  assert.ok(CAMERA_PRESETS.includes(SCHEMA.default_camera));
});
