// The GLB reader: chunks, accessors (float, strided, normalised integers, no buffer view), bad input,
// and the repository's own avatar (assets/avatar/avatar.glb, written by converter/gltf).
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { parseGlb, readAccessor } from '../src/player/glb.js';
import { readHandPaths } from '../src/player/handpaths.js';

const pad4 = (n) => (n + 3) & ~3;

/** A GLB of `json` and the bytes `bin` (chunks padded as the spec says: JSON with spaces, BIN with zeros). */
function makeGlb(json, bin) {
  const text = new TextEncoder().encode(JSON.stringify(json));
  const jsonLen = pad4(text.length);
  const binLen = bin ? pad4(bin.byteLength) : 0;
  const total = 12 + 8 + jsonLen + (bin ? 8 + binLen : 0);
  const buf = new ArrayBuffer(total);
  const view = new DataView(buf);
  const bytes = new Uint8Array(buf);
  view.setUint32(0, 0x46546c67, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonLen, true);
  view.setUint32(16, 0x4e4f534a, true);
  bytes.fill(0x20, 20, 20 + jsonLen);
  bytes.set(text, 20);
  if (bin) {
    const at = 20 + jsonLen;
    view.setUint32(at, binLen, true);
    view.setUint32(at + 4, 0x004e4942, true);
    bytes.set(new Uint8Array(bin.buffer, bin.byteOffset, bin.byteLength), at + 8);
  }
  return buf;
}

test('floats, strided int16 normalised rotations, and an accessor without a buffer view', () => {
  const floats = new Float32Array([0, 0.5, 1]);
  // Two VEC4 int16 keys, each followed by 8 bytes of another attribute (stride 16).
  const shorts = new Int16Array([32767, 0, -32767, -32768, 0, 0, 0, 0, 16384, 0, 0, 32767, 0, 0, 0, 0]);
  const bin = new Uint8Array(12 + shorts.byteLength);
  bin.set(new Uint8Array(floats.buffer), 0);
  bin.set(new Uint8Array(shorts.buffer), 12);
  const json = {
    asset: { version: '2.0' },
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 12 }, { buffer: 0, byteOffset: 12, byteLength: 32, byteStride: 16 }],
    accessors: [
      { bufferView: 0, componentType: 5126, count: 3, type: 'SCALAR' },
      { bufferView: 1, componentType: 5122, normalized: true, count: 2, type: 'VEC4' },
      { componentType: 5126, count: 2, type: 'VEC3' },
    ],
    animations: [{ extras: { duration: 1 } }],
  };
  const gltf = parseGlb(makeGlb(json, bin));
  assert.equal(gltf.json.animations[0].extras.duration, 1);
  assert.deepEqual(Array.from(readAccessor(gltf, 0)), [0, 0.5, 1]);
  const q = Array.from(readAccessor(gltf, 1));
  assert.deepEqual(q.slice(0, 4), [1, 0, -1, -1]); // -32768 clamps to -1 as the spec says
  assert.ok(Math.abs(q[4] - 16384 / 32767) < 1e-7 && q[7] === 1);
  assert.deepEqual(Array.from(readAccessor(gltf, 2)), [0, 0, 0, 0, 0, 0]);
});

test('what is not a GLB is refused with a reason', () => {
  assert.throws(() => parseGlb(new ArrayBuffer(8)), /not a GLB/);
  assert.throws(() => parseGlb(new TextEncoder().encode('maingloss,duration\nINDEX,1\n').buffer), /not a GLB/);
  const noJson = new ArrayBuffer(20);
  new DataView(noJson).setUint32(0, 0x46546c67, true);
  assert.throws(() => parseGlb(noJson), /without a JSON chunk/);
});

test("the repository's avatar: its skin's bind matrices read as one 4x4 per joint", () => {
  const file = readFileSync(new URL('../../assets/avatar/avatar.glb', import.meta.url));
  const gltf = parseGlb(file.buffer.slice(file.byteOffset, file.byteOffset + file.byteLength));
  const skin = gltf.json.skins[0];
  const ibm = readAccessor(gltf, skin.inverseBindMatrices);
  assert.equal(ibm.length, skin.joints.length * 16);
  assert.ok(ibm.every(Number.isFinite));
  assert.equal(ibm[15], 1); // an affine matrix: last element 1
  const names = new Set(skin.joints.map((j) => gltf.json.nodes[j].name));
  for (const name of ['pelvis', 'head', 'hand_l', 'hand_r']) assert.ok(names.has(name), name);
});

test('hand paths of an edit: views into the after / before accessors, before only where moved', () => {
  // after: row 1 dom (2 points), row 2 dom (3 points); before: row 2 dom only (it was moved).
  const after = new Float32Array([0, 1, 2, 3, 4, 5, 10, 11, 12, 13, 14, 15, 16, 17, 18]);
  const before = new Float32Array([20, 21, 22, 23, 24, 25, 26, 27, 28]);
  const bin = new Uint8Array(after.byteLength + before.byteLength);
  bin.set(new Uint8Array(after.buffer), 0);
  bin.set(new Uint8Array(before.buffer), after.byteLength);
  const json = {
    asset: { version: '2.0' },
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: after.byteLength },
      { buffer: 0, byteOffset: after.byteLength, byteLength: before.byteLength }],
    accessors: [{ bufferView: 0, componentType: 5126, count: 5, type: 'VEC3' },
      { bufferView: 1, componentType: 5126, count: 3, type: 'VEC3' }],
    extras: { hand_paths: { after: 0, before: 1, paths: [
      { row: 1, side: 'dom', frame: 0, count: 2, after: 0 },
      { row: 2, side: 'dom', frame: 2, count: 3, after: 2, before: 0 },
      { row: 2, side: 'ndom', frame: 2, count: 9, after: 2 }, // runs past the data: left out
      { row: 3, side: 'left', frame: 5, count: 2, after: 0 }, // not a side
    ] } },
  };
  const paths = readHandPaths(parseGlb(makeGlb(json, bin)));
  assert.deepEqual([...paths.keys()], [1, 2]);
  assert.deepEqual(Array.from(paths.get(1).dom.after), [0, 1, 2, 3, 4, 5]);
  assert.equal(paths.get(1).dom.before, paths.get(1).dom.after); // not moved: the same points
  assert.deepEqual(Array.from(paths.get(2).dom.after), [10, 11, 12, 13, 14, 15, 16, 17, 18]);
  assert.deepEqual(Array.from(paths.get(2).dom.before), [20, 21, 22, 23, 24, 25, 26, 27, 28]);
  assert.equal(paths.get(2).ndom, undefined);
  assert.equal(readHandPaths(parseGlb(makeGlb({ asset: { version: '2.0' } }))), null);
  const dangling = { asset: { version: '2.0' }, extras: { hand_paths: { after: 7, paths: [{ row: 1, side: 'dom', frame: 0, count: 2, after: 0 }] } } };
  assert.equal(readHandPaths(parseGlb(makeGlb(dangling))).size, 0); // an accessor that is not there: no paths
});

test('tightly packed normalised shorts and bytes read through one typed view, as the strided path reads them', () => {
  const shorts = new Int16Array([32767, -32768, 16384, 0, 1, -1, 0, 32767]);
  const bytes = new Uint8Array([255, 0, 51, 128]);
  const bin = new Uint8Array(shorts.byteLength + bytes.byteLength);
  bin.set(new Uint8Array(shorts.buffer), 0);
  bin.set(bytes, shorts.byteLength);
  const json = {
    asset: { version: '2.0' },
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 16 }, { buffer: 0, byteOffset: 16, byteLength: 4 }],
    accessors: [{ bufferView: 0, componentType: 5122, normalized: true, count: 2, type: 'VEC4' },
      { bufferView: 1, componentType: 5121, normalized: true, count: 4, type: 'SCALAR' },
      { bufferView: 0, componentType: 5122, count: 2, type: 'VEC4' }],
  };
  const gltf = parseGlb(makeGlb(json, bin));
  const q = readAccessor(gltf, 0);
  assert.ok(q instanceof Float32Array && q.length === 8);
  assert.deepEqual(Array.from(q).slice(0, 2), [1, -1]);
  assert.ok(Math.abs(q[2] - 16384 / 32767) < 1e-7 && Math.abs(q[5] + 1 / 32767) < 1e-7 && q[7] === 1);
  assert.deepEqual(Array.from(readAccessor(gltf, 1)), [1, 0, 51 / 255, 128 / 255].map(Math.fround));
  assert.deepEqual(Array.from(readAccessor(gltf, 2)), Array.from(shorts)); // not normalised: as stored
});
