// Minimal glTF 2.0 binary reader: JSON chunk, BIN chunk and accessor decoding.
// The animation GLB's channels are read directly (not through GLTFLoader) so tracks can be bound by
// joint name onto a separately loaded avatar, whatever names three.js would have made unique.

const GLB_MAGIC = 0x46546c67;
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };
const TYPED = {
  5120: [Int8Array, 127], 5121: [Uint8Array, 255], 5122: [Int16Array, 32767],
  5123: [Uint16Array, 65535], 5125: [Uint32Array, 0], 5126: [Float32Array, 0],
};

/** Splits a GLB into its JSON document and binary chunk; throws on anything that is not a GLB. */
export function parseGlb(arrayBuffer) {
  const view = new DataView(arrayBuffer);
  if (arrayBuffer.byteLength < 20 || view.getUint32(0, true) !== GLB_MAGIC) {
    throw new Error('not a GLB file (bad magic)');
  }
  let offset = 12;
  let json = null;
  let bin = null;
  while (offset + 8 <= arrayBuffer.byteLength) {
    const length = view.getUint32(offset, true);
    const type = view.getUint32(offset + 4, true);
    const start = offset + 8;
    if (type === CHUNK_JSON) json = JSON.parse(new TextDecoder().decode(new Uint8Array(arrayBuffer, start, length)));
    else if (type === CHUNK_BIN) bin = new Uint8Array(arrayBuffer, start, length);
    offset = start + length;
  }
  if (!json) throw new Error('GLB without a JSON chunk');
  return { json, bin };
}

/** An accessor's data as a Float32Array (normalised integers scaled to [-1, 1] / [0, 1]). */
export function readAccessor(gltf, index) {
  const { json, bin } = gltf;
  const acc = json.accessors[index];
  const size = COMPONENTS[acc.type];
  const out = new Float32Array(acc.count * size);
  if (acc.bufferView === undefined) return out;
  const bv = json.bufferViews[acc.bufferView];
  const [Typed, norm] = TYPED[acc.componentType];
  const elem = Typed.BYTES_PER_ELEMENT;
  const stride = bv.byteStride || size * elem;
  const base = bin.byteOffset + (bv.byteOffset || 0) + (acc.byteOffset || 0);
  if (stride === size * elem && base % elem === 0) { // tightly packed and aligned: one typed view
    const src = new Typed(bin.buffer, base, acc.count * size);
    if (acc.componentType === 5126) return src.slice();
    if (acc.normalized && norm) {
      for (let i = 0; i < src.length; i++) out[i] = Math.max(src[i] / norm, -1);
    } else {
      out.set(src);
    }
    return out;
  }
  const view = new DataView(bin.buffer);
  const getter = {
    5120: (o) => view.getInt8(o), 5121: (o) => view.getUint8(o),
    5122: (o) => view.getInt16(o, true), 5123: (o) => view.getUint16(o, true),
    5125: (o) => view.getUint32(o, true), 5126: (o) => view.getFloat32(o, true),
  }[acc.componentType];
  for (let i = 0; i < acc.count; i++) {
    for (let c = 0; c < size; c++) {
      let v = getter(base + i * stride + c * elem);
      if (acc.normalized && norm) v = Math.max(v / norm, -1);
      out[i * size + c] = v;
    }
  }
  return out;
}
