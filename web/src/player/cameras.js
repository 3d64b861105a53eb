// Camera presets framed from the avatar's own joints (signer faces +Z, signer's left is +X, metres).
// Which presets exist and their labels come from the generated schema (converter/cameras.py); the
// framing of each is here.
import { Vector3 } from 'three';
import SCHEMA from '../generated/schema.js';

export const CAMERA_PRESETS = SCHEMA.cameras.map((c) => c.name);

const LABELS = Object.fromEntries(SCHEMA.cameras.map((c) => [c.name, c.label]));
export const cameraLabel = (name) => LABELS[name] || name;

/** World positions of the joints presets frame, taken once in the rest pose (framing never follows the motion). */
export function restJoints(nodes) {
  const out = new Map();
  for (const name of ['head', 'pelvis', 'spine_03', 'hand_l', 'hand_r']) {
    const o = nodes.get(name);
    if (o) out.set(name, o.getWorldPosition(new Vector3()));
  }
  return out;
}

function worldOf(joints, name, fallback) {
  return (joints.get(name) || fallback).clone();
}

/**
 * Position and target for a preset. The signing space (hips to just above the head, elbows out) is
 * framed for the camera's vertical fov and aspect; "hands" frames the signing space before the chest.
 */
export function presetView(name, joints, height, fovDeg, aspect) {
  const head = worldOf(joints, 'head', new Vector3(0, height * 0.92, 0));
  const hips = worldOf(joints, 'pelvis', new Vector3(0, height * 0.53, 0));
  const top = head.y + height * 0.13;
  const bottom = hips.y - height * 0.1;
  const halfFov = (fovDeg * Math.PI) / 360;
  const fit = (halfH, halfW) => Math.max(halfH / Math.tan(halfFov), halfW / (Math.tan(halfFov) * aspect));
  let target = new Vector3(0, (top + bottom) / 2, head.z);
  let dist = fit(((top - bottom) / 2) * 1.04, height * (aspect < 1 ? 0.3 : 0.36)); // portrait: a little tighter
  // When the width decides the distance (portrait views), more than hips-to-head is visible: keep the
  // head near the top and show more of the body below, rather than empty space above.
  const visibleHalf = dist * Math.tan(halfFov);
  target.y = Math.min(target.y, top - visibleHalf * 0.98);
  let dir = new Vector3(0, 0.06, 1);
  if (name === 'three-quarter') dir = new Vector3(-0.7, 0.1, 0.75);
  else if (name === 'side') dir = new Vector3(-1, 0.06, 0.05);
  else if (name === 'hands') {
    // The signing space in front of the chest, where the hands work: a fixed view (pure in t).
    const chest = worldOf(joints, 'spine_03', new Vector3(0, height * 0.72, 0));
    target = new Vector3(0, chest.y + height * 0.03, chest.z + height * 0.1);
    dist = fit(height * 0.14, height * 0.17);
    dir = new Vector3(-0.18, 0.12, 1);
  }
  dir.normalize();
  return { position: target.clone().addScaledVector(dir, dist), target };
}
