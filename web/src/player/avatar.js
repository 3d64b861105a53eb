// Loads an avatar GLB once per URL (shared by every player on the page) and hands out instances.
// Any GLB with a humanoid skeleton works: the built-in avatar, a VRM 1.0, a Mixamo-rigged GLB. For a
// user's avatar the server retargets the animation (it is sent `avatarRig(gltf)`, the node tree).
import { Box3, Vector3 } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';

const cache = new Map();
const GLB_MAGIC = 0x46546c67; // 'glTF'

/** The parsed avatar glTF for a URL; one download and parse per URL for the whole page. A URL that
 * does not answer, or answers something that is not a GLB, is an error naming the URL. */
export function loadAvatarGltf(url) {
  if (!cache.has(url)) {
    const promise = fetchGlb(url).then((buffer) => gltfLoader().parseAsync(buffer, baseOf(url)))
      .catch((err) => {
        cache.delete(url);
        throw new Error(err.avatarMessage || `could not load the avatar from ${url}: ${err.message || err}`);
      });
    cache.set(url, promise);
  }
  return cache.get(url);
}

/** A GLTFLoader that also reads compressed meshes (EXT_meshopt_compression, as the built-in avatar
 * is stored; KHR_mesh_quantization needs nothing more). */
export function gltfLoader() {
  return new GLTFLoader().setMeshoptDecoder(MeshoptDecoder);
}

async function fetchGlb(url) {
  let res;
  try {
    res = await fetch(url);
  } catch (err) {
    throw named(`could not load the avatar from ${url}: ${err.message || err}`);
  }
  if (!res.ok) throw named(`could not load the avatar from ${url}: ${res.status} ${res.statusText}`);
  const buffer = await res.arrayBuffer();
  if (buffer.byteLength < 12 || new DataView(buffer).getUint32(0, true) !== GLB_MAGIC) {
    throw named(`the avatar at ${url} is not a GLB file (a binary glTF, such as a VRM 1.0 or a Mixamo GLB)`);
  }
  return buffer;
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
  const root = SkeletonUtils.clone(gltf.scene);
  root.traverse((o) => {
    if (o.isMesh) {
      o.frustumCulled = false; // skinned bounds do not follow the pose; never cull the signer
      o.castShadow = true;
      if (o.morphTargetInfluences) o.morphTargetInfluences.fill(0);
    }
  });
  return root;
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

/** Height and centre of the avatar in its rest pose, for camera framing. */
export function measureAvatar(root) {
  const box = new Box3().setFromObject(root, true);
  const size = box.getSize(new Vector3());
  const centre = box.getCenter(new Vector3());
  return { box, size, centre, height: size.y || 1.7 };
}
