// Camera presets framed from the avatar's own joints (signer faces +Z, signer's left is +X, metres).
import { Vector3 } from 'three';

export const CAMERA_PRESETS = ['front', 'three-quarter', 'side', 'hands'];

const LABELS = { front: 'Front', 'three-quarter': 'Three-quarter', side: 'Side', hands: 'Hands' };
export const cameraLabel = (name) => LABELS[name] || name;

function worldOf(nodes, name, fallback) {
  const o = nodes.get(name);
  return o ? o.getWorldPosition(new Vector3()) : fallback.clone();
}

/**
 * Position and target for a preset. The signing space (hips to just above the head, elbows out) is
 * framed for the camera's vertical fov and aspect; "hands" frames the signing space before the chest.
 */
export function presetView(name, nodes, height, fovDeg, aspect) {
  const head = worldOf(nodes, 'head', new Vector3(0, height * 0.92, 0));
  const hips = worldOf(nodes, 'pelvis', new Vector3(0, height * 0.53, 0));
  const top = head.y + height * 0.09;
  const bottom = hips.y - height * 0.08;
  const halfFov = (fovDeg * Math.PI) / 360;
  const fit = (halfH, halfW) => Math.max(halfH / Math.tan(halfFov), halfW / (Math.tan(halfFov) * aspect));
  let target = new Vector3(0, (top + bottom) / 2, head.z);
  let dist = fit(((top - bottom) / 2) * 1.06, height * 0.29);
  let dir = new Vector3(0, 0.06, 1);
  if (name === 'three-quarter') dir = new Vector3(-0.7, 0.1, 0.75);
  else if (name === 'side') dir = new Vector3(-1, 0.06, 0.05);
  else if (name === 'hands') {
    // The signing space in front of the chest, where the hands work: a fixed view (pure in t).
    const chest = worldOf(nodes, 'spine_03', new Vector3(0, height * 0.72, 0));
    target = new Vector3(0, (chest.y + hips.y) / 2 + height * 0.03, chest.z + height * 0.12);
    dist = fit(height * 0.19, height * 0.2);
    dir = new Vector3(-0.2, 0.35, 1);
  }
  dir.normalize();
  return { position: target.clone().addScaledVector(dir, dist), target };
}
