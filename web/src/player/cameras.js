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
 * framed for the camera's vertical fov and aspect; "hands" frames both wrists as they are now.
 */
export function presetView(name, nodes, height, fovDeg, aspect) {
  const ground = new Vector3(0, 0, 0);
  const head = worldOf(nodes, 'head', new Vector3(0, height * 0.92, 0));
  const hips = worldOf(nodes, 'pelvis', new Vector3(0, height * 0.53, 0));
  const top = head.y + height * 0.09;
  const bottom = hips.y - height * 0.08;
  const halfFov = (fovDeg * Math.PI) / 360;
  const fit = (halfH, halfW) => Math.max(halfH / Math.tan(halfFov), halfW / (Math.tan(halfFov) * aspect));
  let target = new Vector3(0, (top + bottom) / 2, head.z);
  let dist = fit(((top - bottom) / 2) * 1.06, height * 0.34);
  let dir = new Vector3(0, 0.06, 1);
  if (name === 'three-quarter') dir = new Vector3(-0.7, 0.1, 0.75);
  else if (name === 'side') dir = new Vector3(-1, 0.06, 0.05);
  else if (name === 'hands') {
    const r = worldOf(nodes, 'hand_r', ground);
    const l = worldOf(nodes, 'hand_l', ground);
    target = r.clone().add(l).multiplyScalar(0.5);
    const span = Math.max(r.distanceTo(l) / 2 + 0.12, 0.2);
    dist = fit(span * 0.9, span * 1.1);
    dir = new Vector3(-0.25, 0.25, 1);
  }
  dir.normalize();
  return { position: target.clone().addScaledVector(dir, dist), target };
}
