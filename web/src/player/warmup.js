// Shader warm-up while the avatar downloads. Software WebGL (SwiftShader) and ANGLE build a pipeline
// for each program and vertex layout at the first draw that uses it, about 150 ms each on 2 cores;
// done after the avatar's mesh data has arrived, that is most of the time to first frame. The GLB's
// JSON chunk comes first: from it alone a stand-in is made (the same materials, meshes, skins and
// vertex formats; three zero vertices per primitive, so its draws make no pixel), parsed by the same
// loader and drawn once in the player's scene. The avatar then finds its programs and pipelines made.
import { gltfLoader, prepareInstance } from './avatar.js';

// A 1x1 white PNG for every image (a texture's size and pixels do not change the program).
const PNG = Uint8Array.from(atob('iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAAC0lEQVR4nGP4DwQACfsD/fteaysAAAAASUVORK5CYII='),
  (c) => c.charCodeAt(0));
const STAND_IN_VERTICES = 3;
// Extensions whose data the stand-in replaces (mesh and texture compression).
const DATA_EXTENSIONS = new Set(['EXT_meshopt_compression', 'KHR_draco_mesh_compression', 'KHR_texture_basisu',
  'EXT_texture_webp', 'EXT_texture_avif']);

const align4 = (n) => (n + 3) & ~3;

/** The stand-in of a glTF document as a GLB (see above). */
export function standInGlb(json) {
  const used = new Set(); // accessors of mesh primitives: vertex attributes, morph targets, indices
  for (const mesh of json.meshes || []) {
    for (const p of mesh.primitives || []) {
      for (const a of Object.values(p.attributes || {})) used.add(a);
      for (const t of p.targets || []) for (const a of Object.values(t)) used.add(a);
      if (p.indices !== undefined) used.add(p.indices);
    }
  }
  const views = [];
  let size = 0;
  const view = (byteLength, byteStride) => {
    views.push({ buffer: 0, byteOffset: size, byteLength, ...(byteStride ? { byteStride } : {}) });
    size += align4(byteLength);
    return views.length - 1;
  };
  const accessors = (json.accessors || []).map((a, i) => {
    const rest = without(a, ['bufferView', 'byteOffset', 'sparse']);
    const { bufferView, byteOffset = 0 } = a;
    if (!used.has(i)) return rest; // zeros (inverse bind matrices: every skinned vertex at the origin)
    const out = { ...rest, count: STAND_IN_VERTICES };
    const stride = bufferView !== undefined ? json.bufferViews?.[bufferView]?.byteStride : undefined;
    if (stride) { // the avatar's vertex layout (interleaved or padded): the same attribute pointers
      out.bufferView = view(stride * (STAND_IN_VERTICES + 1), stride);
      out.byteOffset = byteOffset % stride;
    }
    return out;
  });
  const images = (json.images || []).map(() => ({ bufferView: view(PNG.byteLength), mimeType: 'image/png' }));
  const imageAt = views.length - images.length;
  const bin = new Uint8Array(align4(size));
  images.forEach((_, k) => bin.set(PNG, views[imageAt + k].byteOffset));
  const doc = {
    ...json,
    accessors,
    bufferViews: views,
    buffers: [{ byteLength: bin.byteLength }],
    images,
    textures: (json.textures || []).map((t) => ({ ...without(t, ['extensions']), source: sourceOf(t) })),
    meshes: (json.meshes || []).map((m) => ({ ...m, primitives: m.primitives.map((p) => without(p, ['extensions'])) })),
    animations: [],
    extensionsUsed: (json.extensionsUsed || []).filter((e) => !DATA_EXTENSIONS.has(e)),
    extensionsRequired: (json.extensionsRequired || []).filter((e) => !DATA_EXTENSIONS.has(e)),
  };
  if (!images.length) delete doc.images;
  return glbOf(doc, bin);
}

/** Resolves once the GPU process has run every command issued so far (a fence, polled; no stall). */
function gpuDone(gl) {
  const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
  gl.flush();
  return new Promise((resolve) => {
    const poll = () => {
      if (gl.isContextLost() || gl.getSyncParameter(sync, gl.SYNC_STATUS) === gl.SIGNALED) {
        gl.deleteSync(sync);
        resolve();
      } else setTimeout(poll, 4);
    };
    poll();
  });
}

function without(object, keys) {
  return Object.fromEntries(Object.entries(object).filter(([k]) => !keys.includes(k)));
}

/** A texture's image, also when only an extension names it (EXT_texture_webp, KHR_texture_basisu). */
function sourceOf(texture) {
  return texture.source ?? Object.values(texture.extensions || {}).find((e) => e?.source !== undefined)?.source ?? 0;
}

function glbOf(doc, bin) {
  const text = new TextEncoder().encode(JSON.stringify(doc));
  const jsonLength = align4(text.byteLength);
  const out = new Uint8Array(12 + 8 + jsonLength + 8 + bin.byteLength);
  const view = new DataView(out.buffer);
  view.setUint32(0, 0x46546c67, true); // 'glTF'
  view.setUint32(4, 2, true);
  view.setUint32(8, out.byteLength, true);
  view.setUint32(12, jsonLength, true);
  view.setUint32(16, 0x4e4f534a, true); // JSON
  out.fill(0x20, 20, 20 + jsonLength);
  out.set(text, 20);
  view.setUint32(20 + jsonLength, bin.byteLength, true);
  view.setUint32(24 + jsonLength, 0x004e4942, true); // BIN
  out.set(bin, 28 + jsonLength);
  return out.buffer;
}

/**
 * Draws the stand-in of `json` once in `scene` (every program's link checked first, so the draws
 * queue without waiting on each other). Resolves to a function that frees the stand-in: call it once
 * the avatar's own materials hold the programs (freeing earlier would delete them).
 */
export async function warmUp(renderer, scene, camera, json) {
  const gltf = await gltfLoader().parseAsync(standInGlb(json), '');
  if (renderer.getContext().isContextLost()) return () => {}; // the player went meanwhile
  const root = prepareInstance(gltf.scene);
  scene.add(root);
  try {
    renderer.compile(scene, camera); // the stage's programs too: nothing was drawn before
    await gpuDone(renderer.getContext()); // the links, without blocking this thread meanwhile
    for (const program of renderer.info.programs) program.getUniforms();
    renderer.render(scene, camera);
    performance.mark('mms-player:warm-up-drawn');
  } finally {
    scene.remove(root);
  }
  return () => root.traverse((o) => {
    if (!o.isMesh) return;
    o.geometry.dispose();
    for (const m of [o.material].flat()) {
      for (const value of Object.values(m)) if (value?.isTexture && !value.userData.shared) value.dispose();
      m.dispose();
    }
    o.skeleton?.dispose();
  });
}
