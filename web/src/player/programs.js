// Fewer shader programs for an avatar: three.js makes one program (and software WebGL one pipeline,
// about 150 ms to build on 2 cores) per set of material features. Avatar parts drawn the same way
// (skinned, the same morph targets, the same side) but one with a texture and another with vertex
// colours get both features: a 1x1 white texture and white vertex colours multiply by one, so every
// pixel stays as it was, and the parts share one program.
import { BufferAttribute, DataTexture } from 'three';

const whites = new Map(); // colour space -> a 1x1 white texture, one for every player (never disposed)
function whiteTexture(colorSpace) {
  if (!whites.has(colorSpace)) {
    const t = new DataTexture(new Uint8Array([255, 255, 255, 255]), 1, 1);
    t.colorSpace = colorSpace;
    t.needsUpdate = true;
    t.userData.shared = true;
    whites.set(colorSpace, t);
  }
  return whites.get(colorSpace);
}

/** What splits two meshes into programs other than a texture and vertex colours (see above). */
function drawnAlike(mesh) {
  const g = mesh.geometry;
  const m = mesh.material;
  return [m.type, m.side, m.transparent, m.alphaTest > 0, Boolean(mesh.isSkinnedMesh),
    Object.keys(g.morphAttributes).sort().join(), g.morphAttributes.position?.length || 0,
    Boolean(g.attributes.uv), Boolean(g.attributes.tangent)].join('|');
}

/** Gives the avatar's meshes under `root` the shared features (idempotent; geometry and materials
 * may be shared with other instances). Only MeshStandardMaterial-like materials with a single
 * material per mesh are touched. */
export function shareAvatarPrograms(root) {
  const groups = new Map();
  root.traverse((o) => {
    if (!o.isMesh || Array.isArray(o.material) || !o.material.isMeshStandardMaterial) return;
    const key = drawnAlike(o);
    if (!groups.has(key)) groups.set(key, []);
    groups.get(key).push(o);
  });
  for (const meshes of groups.values()) {
    if (meshes.length < 2) continue;
    const mapped = meshes.find((o) => o.material.map);
    const coloured = meshes.find((o) => o.material.vertexColors && o.geometry.attributes.color);
    for (const o of meshes) {
      const { material, geometry } = o;
      if (mapped && !material.map && geometry.attributes.uv) {
        material.map = whiteTexture(mapped.material.map.colorSpace);
        material.needsUpdate = true;
      }
      if (coloured && !(material.vertexColors && geometry.attributes.color)) {
        const like = coloured.geometry.attributes.color;
        const n = geometry.attributes.position.count;
        const array = new like.array.constructor(n * like.itemSize).fill(like.normalized ? maxOf(like.array) : 1);
        geometry.setAttribute('color', new BufferAttribute(array, like.itemSize, like.normalized));
        material.vertexColors = true;
        material.needsUpdate = true;
      }
    }
  }
  return root;
}

const MAX = new Map([[Uint8Array, 255], [Uint16Array, 65535], [Int8Array, 127], [Int16Array, 32767]]);
function maxOf(array) {
  return MAX.get(array.constructor) ?? 1;
}
