// Loads the avatar GLB once per URL (shared by every player on the page) and hands out instances.
import { Box3, Vector3 } from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';

const cache = new Map();

/** The parsed avatar glTF for a URL; one download and parse per URL for the whole page. */
export function loadAvatarGltf(url) {
  if (!cache.has(url)) {
    const promise = new GLTFLoader().loadAsync(url).catch((err) => {
      cache.delete(url);
      throw new Error(`could not load the avatar from ${url}: ${err.message || err}`);
    });
    cache.set(url, promise);
  }
  return cache.get(url);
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

/** Height and centre of the avatar in its rest pose, for camera framing. */
export function measureAvatar(root) {
  const box = new Box3().setFromObject(root, true);
  const size = box.getSize(new Vector3());
  const centre = box.getCenter(new Vector3());
  return { box, size, centre, height: size.y || 1.7 };
}
