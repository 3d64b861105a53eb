// Loads an avatar GLB once per URL (shared by every player on the page) and hands out instances.
// Any GLB with a humanoid skeleton works: the built-in avatar, a VRM 1.0, a Mixamo-rigged GLB. For a
// user's avatar the server retargets the animation (it is sent `avatarRig(gltf)`, the node tree).
import { Box3, Vector3 } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';
import { shareAvatarPrograms } from './programs.js';

const cache = new Map(); // url -> {document, gltf, loaded}
const GLB_MAGIC = 0x46546c67; // 'glTF'
const CHUNK_JSON = 0x4e4f534a;

function entry(url) {
  if (!cache.has(url)) {
    let tell;
    const document = new Promise((resolve) => { tell = resolve; });
    const item = { document, loaded: false };
    item.gltf = fetchGlb(url, tell).then((buffer) => gltfLoader().parseAsync(buffer, baseOf(url)))
      .then((gltf) => { performance.mark('mms-player:avatar-parsed'); item.loaded = true; return gltf; })
      .catch((err) => {
        cache.delete(url);
        throw new Error(err.avatarMessage || `could not load the avatar from ${url}: ${err.message || err}`);
      })
      .finally(() => tell(null));
    cache.set(url, item);
  }
  return cache.get(url);
}

/** The parsed avatar glTF for a URL; one download and parse per URL for the whole page. A URL that
 * does not answer, or answers something that is not a GLB, is an error naming the URL. */
export function loadAvatarGltf(url) {
  return entry(url).gltf;
}

/** The avatar GLB's JSON document (materials, meshes, accessors, skins) as soon as its first chunk
 * has arrived, long before the mesh data: null when the GLB is already parsed, or never will be. */
export function avatarDocument(url) {
  const item = entry(url);
  return item.loaded ? Promise.resolve(null) : item.document;
}

/** A GLTFLoader that also reads compressed meshes (EXT_meshopt_compression, as the built-in avatar
 * is stored; KHR_mesh_quantization needs nothing more). */
export function gltfLoader() {
  return new GLTFLoader().setMeshoptDecoder(MeshoptDecoder);
}

async function fetchGlb(url, onDocument) {
  let res;
  try {
    res = await fetch(url);
  } catch (err) {
    throw named(`could not load the avatar from ${url}: ${err.message || err}`);
  }
  if (!res.ok) throw named(`could not load the avatar from ${url}: ${res.status} ${res.statusText}`);
  const buffer = await readBody(res, onDocument);
  if (buffer.byteLength < 12 || new DataView(buffer).getUint32(0, true) !== GLB_MAGIC) {
    throw named(`the avatar at ${url} is not a GLB file (a binary glTF, such as a VRM 1.0 or a Mixamo GLB)`);
  }
  return buffer;
}

/** The body as one ArrayBuffer, read as it streams in: `onDocument(json)` as soon as the GLB's JSON
 * chunk (the first one) is complete. */
async function readBody(res, onDocument) {
  if (!res.body) return res.arrayBuffer();
  const reader = res.body.getReader();
  const parts = [];
  let size = 0;
  let told = false;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    parts.push(value);
    size += value.byteLength;
    if (!told && size >= 20) told = tellDocument(join(parts, size), onDocument);
  }
  const all = join(parts, size);
  return all.byteOffset === 0 && all.buffer.byteLength === size ? all.buffer : all.slice().buffer;
}

/** Whether the GLB's JSON chunk is complete in `bytes` (then it went to onDocument, or was no GLB). */
function tellDocument(bytes, onDocument) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== GLB_MAGIC || view.getUint32(16, true) !== CHUNK_JSON) return true;
  const length = view.getUint32(12, true);
  if (bytes.byteLength < 20 + length) return false;
  performance.mark('mms-player:avatar-document');
  try {
    onDocument(JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length))));
  } catch {
    onDocument(null); // the loader reports what is wrong with it
  }
  return true;
}

function join(parts, size) {
  if (parts.length === 1) return parts[0];
  const out = new Uint8Array(size);
  let at = 0;
  for (const p of parts) { out.set(p, at); at += p.byteLength; }
  parts.splice(0, parts.length, out);
  return out;
}

function named(message) {
  const err = new Error(message);
  err.avatarMessage = message;
  return err;
}

function baseOf(url) {
  const i = url.lastIndexOf('/');
  return i >= 0 ? url.slice(0, i + 1) : '';
}

/** A fresh, independently animatable copy of the avatar (bones cloned with their skinned meshes). */
export async function instantiateAvatar(url) {
  const gltf = await loadAvatarGltf(url);
  return prepareInstance(SkeletonUtils.clone(gltf.scene));
}

/** The avatar's meshes as a player draws them (also the shader warm-up's stand-in, warmup.js). */
export function prepareInstance(root) {
  root.traverse((o) => {
    if (o.isMesh) {
      o.frustumCulled = false; // skinned bounds do not follow the pose; never cull the signer
      o.castShadow = true;
      if (o.morphTargetInfluences) o.morphTargetInfluences.fill(0);
      if (o.isSkinnedMesh && !o.boundingSphere) {
        // three.js sorts draws by a skinned mesh's bounding sphere and, when it has none, skins every
        // vertex on the CPU to make one (~100 ms of the first frame in software WebGL): the bind pose's
        // (the mesh data's own bounds) orders the avatar's parts as well.
        if (!o.geometry.boundingSphere) o.geometry.computeBoundingSphere();
        o.boundingSphere = o.geometry.boundingSphere.clone();
      }
    }
  });
  return shareAvatarPrograms(root);
}

/**
 * What the server needs to retarget onto this avatar (the part `rig` of /api/realize): the glTF
 * document's node tree, skins and VRM humanoid, without meshes, accessors or buffers.
 */
export function avatarRig(gltf) {
  const json = gltf.parser.json;
  const keep = ['name', 'children', 'translation', 'rotation', 'scale', 'matrix'];
  const nodes = (json.nodes || []).map((n) => Object.fromEntries(keep.filter((k) => k in n).map((k) => [k, n[k]])));
  const ext = json.extensions || {};
  const extensions = {};
  if (ext.VRMC_vrm) extensions.VRMC_vrm = { specVersion: ext.VRMC_vrm.specVersion, humanoid: ext.VRMC_vrm.humanoid };
  if (ext.VRM) extensions.VRM = { humanoid: ext.VRM.humanoid };
  return JSON.stringify({
    asset: { version: json.asset?.version || '2.0' },
    scene: json.scene ?? 0,
    scenes: json.scenes || [],
    nodes,
    skins: (json.skins || []).map((s) => ({ joints: s.joints })),
    ...(Object.keys(extensions).length ? { extensions } : {}),
  });
}

/** Height and centre of the avatar in its bind pose, for camera framing: the bounds of its meshes'
 * vertices placed in the world. Not skinned on the CPU (that took ~150 ms of the first frame in software
 * WebGL), and not a geometry's boundingBox, which three.js widens by the morph targets' largest moves
 * (so the height would depend on how the face's targets are split among meshes). */
export function measureAvatar(root) {
  root.updateMatrixWorld(true);
  const box = new Box3();
  const part = new Box3();
  root.traverse((o) => {
    const position = o.isMesh ? o.geometry?.attributes?.position : null;
    if (position) box.union(part.setFromBufferAttribute(position).applyMatrix4(o.matrixWorld));
  });
  const size = box.getSize(new Vector3()); // (0, 0, 0) for no mesh: the height then defaults
  const centre = box.getCenter(new Vector3());
  return { box, size, centre, height: size.y || 1.7 };
}
