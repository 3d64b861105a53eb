// The "mms" animation of a GLB from the server, read as plain data, then bound onto an avatar instance.
import {
  AnimationClip, InterpolateDiscrete, InterpolateLinear, NumberKeyframeTrack,
  QuaternionKeyframeTrack, VectorKeyframeTrack,
} from 'three';
import { parseGlb, readAccessor } from './glb.js';

const FACE_NODE = 'Body';

/**
 * Reads animations[0] of a GLB: channels as {node, path, times, values, interpolation} (node = glTF node
 * name), plus the extras (rows, duration, fps, nonmanuals). Cubic-spline samplers are reduced to their values.
 * `glb`: the GLB's bytes (ArrayBuffer), or the GLB already split by parseGlb (read once by the caller).
 */
export function readAnimationGlb(glb) {
  const gltf = glb?.json ? glb : parseGlb(glb);
  const anim = (gltf.json.animations || [])[0];
  if (!anim) throw new Error('the GLB has no animation');
  const channels = [];
  let end = 0;
  for (const ch of anim.channels) {
    const node = gltf.json.nodes[ch.target.node];
    if (!node || !node.name) continue;
    const sampler = anim.samplers[ch.sampler];
    const times = readAccessor(gltf, sampler.input);
    let values = readAccessor(gltf, sampler.output);
    let interpolation = sampler.interpolation || 'LINEAR';
    if (interpolation === 'CUBICSPLINE') {
      values = dropTangents(values, times.length);
      interpolation = 'LINEAR';
    }
    if (times.length) end = Math.max(end, times[times.length - 1]);
    // morph weights: the names of the targets they drive (ARKit names on our "Body" stand-in)
    const targetNames = ch.target.path === 'weights' ? gltf.json.meshes?.[node.mesh]?.extras?.targetNames : undefined;
    channels.push({ node: node.name, path: ch.target.path, times, values, interpolation,
      ...(Array.isArray(targetNames) ? { targetNames } : {}) });
  }
  const extras = anim.extras || {};
  const rows = Array.isArray(extras.rows) ? extras.rows.map(normaliseRow) : [];
  const duration = Number.isFinite(extras.duration) ? extras.duration : end;
  const nonmanuals = Array.isArray(extras.nonmanuals) ? extras.nonmanuals : []; // MMS extension spans
  return { name: anim.name || 'mms', channels, rows, duration, fps: extras.fps || 60, nonmanuals };
}

function dropTangents(values, count) {
  const size = values.length / (count * 3);
  const out = new Float32Array(count * size);
  for (let i = 0; i < count; i++) out.set(values.subarray((i * 3 + 1) * size, (i * 3 + 2) * size), i * size);
  return out;
}

function normaliseRow(r, i) {
  return {
    row: r.row ?? i + 1,
    gloss: String(r.gloss ?? ''),
    ...(typeof r.caption === 'string' ? { caption: r.caption } : {}),
    start: Number(r.start) || 0,
    end: Number(r.end) || 0,
    hold: Boolean(r.hold),
    part_of: r.part_of ?? null,
    inflections: Array.isArray(r.inflections) ? r.inflections.map(String) : [],
  };
}

/** Objects of an avatar instance by their glTF node name (GLTFLoader keeps it in userData.name). */
export function nodesByName(root) {
  const map = new Map();
  root.traverse((o) => {
    const name = o.userData?.name ?? o.name;
    if (name && !map.has(name)) map.set(name, o);
  });
  return map;
}

/** The meshes with morph targets under the avatar's face node (one glTF mesh may become several);
 * `anywhere`: every mesh of the avatar with morph targets (weights bound by target name). */
export function faceMeshes(root, anywhere = false) {
  const body = anywhere ? null : nodesByName(root).get(FACE_NODE);
  const meshes = [];
  (body || root).traverse((o) => { if (o.morphTargetInfluences?.length) meshes.push(o); });
  return meshes;
}

/** A weights track for one mesh: by target name when the channel names its targets (so an avatar with
 * other or fewer face targets gets only the ones it has), else by index. Null when nothing matches.
 * `shared`: values already laid out for another mesh, by layout (the avatar's face meshes have the same
 * targets in the same order: one array serves them all, and the channel's own when it is the layout). */
function weightsTrack(ch, mesh, mode, shared = new Map()) {
  const n = mesh.morphTargetInfluences.length;
  const count = ch.times.length;
  const stride = ch.values.length / count;
  const pairs = []; // [index in the channel, index in the mesh]
  if (ch.targetNames) {
    const dict = mesh.morphTargetDictionary || {};
    ch.targetNames.forEach((name, k) => { if (k < stride && name in dict) pairs.push([k, dict[name]]); });
  } else {
    for (let k = 0; k < Math.min(n, stride); k++) pairs.push([k, k]);
  }
  if (!pairs.length) return null;
  const layout = `${n}:${pairs.join(';')}`;
  let values = shared.get(layout);
  if (!values) {
    const identity = n === stride && pairs.length === n && pairs.every(([k, m]) => k === m);
    if (identity) values = ch.values;
    else {
      values = new Float32Array(count * n);
      for (const [k, m] of pairs) for (let i = 0; i < count; i++) values[i * n + m] = ch.values[i * stride + k];
    }
    shared.set(layout, values);
  }
  return { track: new NumberKeyframeTrack(`${mesh.uuid}.morphTargetInfluences`, ch.times, values, mode), bound: pairs.length };
}

/**
 * An AnimationClip whose tracks target the given avatar instance's objects by uuid (robust to the
 * renaming three.js does), so one animation can drive several avatar instances.
 */
export function bindAnimation(animation, root) {
  const nodes = nodesByName(root);
  const tracks = [];
  const missing = [];
  let faceTargets = 0; // avatar morph targets the face channel drives
  let faceChannel = false;
  for (const ch of animation.channels) {
    const mode = ch.interpolation === 'STEP' ? InterpolateDiscrete : InterpolateLinear;
    if (ch.path === 'weights') {
      faceChannel = true;
      const shared = new Map();
      for (const mesh of faceMeshes(root, Boolean(ch.targetNames))) {
        const bound = weightsTrack(ch, mesh, mode, shared);
        if (bound) { tracks.push(bound.track); faceTargets += bound.bound; }
      }
      continue;
    }
    const target = nodes.get(ch.node);
    if (!target) { missing.push(ch.node); continue; }
    const Track = { rotation: QuaternionKeyframeTrack, translation: VectorKeyframeTrack, scale: VectorKeyframeTrack }[ch.path];
    const prop = { rotation: 'quaternion', translation: 'position', scale: 'scale' }[ch.path];
    if (!Track) continue;
    tracks.push(new Track(`${target.uuid}.${prop}`, ch.times, ch.values, mode));
  }
  const clip = new AnimationClip(animation.name, animation.duration, tracks);
  return { clip, missing, faceChannel, faceTargets };
}
