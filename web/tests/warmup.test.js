// The shader warm-up's stand-in (web/src/player/warmup.js) of the repository's web avatar: the same
// materials, meshes, skins and node tree, the same vertex formats (type, component type, normalised,
// stride), three zero vertices per primitive, no compressed data, and a small file.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { parseGlb } from '../src/player/glb.js';
import { standInGlb } from '../src/player/warmup.js';

const bytes = readFileSync(new URL('../../assets/avatar/avatar.web.glb', import.meta.url));
const plain = (x) => JSON.parse(JSON.stringify(x)); // as a GLB stores it (-0 is 0)
const avatar = parseGlb(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength)).json;

function primitiveAccessors(json) {
  return json.meshes.flatMap((m) => m.primitives.flatMap((p) => [
    ...Object.values(p.attributes), ...(p.targets || []).flatMap((t) => Object.values(t)), p.indices,
  ])).filter((a) => a !== undefined);
}

test('the stand-in keeps what decides the programs: materials, meshes, skins, nodes', () => {
  const stand = parseGlb(standInGlb(avatar)).json;
  for (const key of ['materials', 'nodes', 'skins', 'scenes', 'samplers']) assert.deepEqual(stand[key], plain(avatar[key]), key);
  assert.equal(stand.meshes.length, avatar.meshes.length);
  stand.meshes.forEach((m, i) => assert.deepEqual(m.primitives, plain(avatar.meshes[i].primitives)));
  assert.equal(stand.textures.length, avatar.textures.length);
  assert.equal(stand.images.length, avatar.images.length);
});

test('every vertex format as the avatar has it, three zero vertices per primitive', () => {
  const glb = standInGlb(avatar);
  const { json, bin } = parseGlb(glb);
  const used = new Set(primitiveAccessors(avatar));
  avatar.accessors.forEach((a, i) => {
    const s = json.accessors[i];
    for (const key of ['type', 'componentType', 'normalized']) assert.equal(s[key], a[key], `accessor ${i} ${key}`);
    assert.equal(s.sparse, undefined);
    if (!used.has(i)) return assert.equal(s.count, a.count); // e.g. inverse bind matrices, all zero
    assert.equal(s.count, 3);
    const stride = a.bufferView !== undefined ? avatar.bufferViews[a.bufferView].byteStride : undefined;
    assert.equal(s.bufferView !== undefined ? json.bufferViews[s.bufferView].byteStride : undefined, stride);
  });
  for (const v of json.bufferViews.slice(0, -json.images.length)) {
    assert.ok(bin.subarray(v.byteOffset, v.byteOffset + v.byteLength).every((b) => b === 0));
  }
  assert.ok(!json.extensionsRequired.includes('EXT_meshopt_compression'));
  assert.ok(json.bufferViews.every((v) => !v.extensions));
  assert.ok(glb.byteLength < 0.2 * bytes.byteLength, `${glb.byteLength} B`);
});

test('images become a PNG the loader can decode', () => {
  const { json, bin } = parseGlb(standInGlb(avatar));
  for (const image of json.images) {
    const v = json.bufferViews[image.bufferView];
    assert.equal(image.mimeType, 'image/png');
    assert.deepEqual([...bin.subarray(v.byteOffset, v.byteOffset + 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  }
});
