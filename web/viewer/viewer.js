// Minimal avatar viewer: loads the default avatar GLB and exposes a script API on window.viewer.
//   await viewer.ready
//   viewer.setPose({ jointName: [x, y, z, w], ... })  local rotations (rests are identity), or null = rest
//   viewer.setMorph(name, weight) / viewer.setMorphs({ name: weight }) ARKit face weights 0..1
//   viewer.reset()  rest pose, neutral face
//   viewer.setView("full" | "upper" | "face"), viewer.frameJoint(name, size, azimuthDeg, elevationDeg)
//   viewer.project(jointName | [x, y, z]) -> {x, y} canvas pixels; viewer.pixels() -> {width, height, rgba}
// Every call renders once (no animation loop: frames are drawn on demand, which keeps it deterministic).
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const params = new URLSearchParams(location.search);
const src = params.get("src") || "/assets/avatar/avatar.glb";
const canvas = document.getElementById("viewer");
const status = document.getElementById("status");

const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.outputColorSpace = THREE.SRGBColorSpace;
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xe9ecef);
const camera = new THREE.PerspectiveCamera(30, 1, 0.05, 50);

scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.6));
const key = new THREE.DirectionalLight(0xffffff, 2.2);
key.position.set(1.2, 2.5, 3.0);
scene.add(key);
const fill = new THREE.DirectionalLight(0xffffff, 0.6);
fill.position.set(-2.0, 1.5, 1.0);
scene.add(fill);

const joints = new Map(); // name -> Bone
const morphMeshes = []; // meshes under the "Body" node
let currentView = params.get("view") || "full";

function resize() {
  const w = canvas.clientWidth || window.innerWidth;
  const h = canvas.clientHeight || window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

function jointWorld(name) {
  const bone = joints.get(name);
  if (!bone) throw new Error(`unknown joint ${name}`);
  bone.updateWorldMatrix(true, false);
  return new THREE.Vector3().setFromMatrixPosition(bone.matrixWorld);
}

// Frame a vertical span [y0, y1] and at least +-halfWidth around x = 0 (metres), seen from +Z.
function frame(y0, y1, z, halfWidth = 0) {
  const height = (y1 - y0) * 1.08;
  const tan = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  const dist = Math.max(height / 2 / tan, (halfWidth * 1.08) / (tan * camera.aspect));
  const cy = (y0 + y1) / 2;
  camera.position.set(0, cy, z + dist);
  camera.lookAt(0, cy, z);
  camera.updateMatrixWorld();
}

function setView(view) {
  currentView = view;
  const head = jointWorld("head");
  const hips = jointWorld("pelvis");
  if (view === "face") frame(head.y - 0.1, head.y + 0.21, head.z, 0.11);
  else if (view === "upper") frame(hips.y - 0.1, head.y + 0.2, hips.z, 0.42);
  else if (view === "full") frame(0, head.y + 0.25, hips.z);
  else throw new Error(`unknown view ${view}`);
  return render();
}

// Look at a joint's current position from a direction (degrees; azimuth 0 = from +Z, 90 = from +X).
function frameJoint(name, size = 0.3, azimuth = 0, elevation = 0) {
  const target = jointWorld(name);
  const dist = size / 2 / Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  const az = THREE.MathUtils.degToRad(azimuth);
  const el = THREE.MathUtils.degToRad(elevation);
  const dir = new THREE.Vector3(Math.sin(az) * Math.cos(el), Math.sin(el), Math.cos(az) * Math.cos(el));
  camera.position.copy(target).addScaledVector(dir, dist);
  camera.lookAt(target);
  camera.updateMatrixWorld();
  return render();
}

function render() {
  scene.updateMatrixWorld(true);
  renderer.render(scene, camera);
}

function setPose(pose) {
  for (const [name, q] of Object.entries(pose || {})) {
    const bone = joints.get(name);
    if (!bone) throw new Error(`unknown joint ${name}`);
    if (q === null) bone.quaternion.identity();
    else bone.quaternion.set(q[0], q[1], q[2], q[3]).normalize();
  }
  render();
}

function setMorphs(weights) {
  for (const [name, w] of Object.entries(weights)) {
    let found = false;
    for (const mesh of morphMeshes) {
      const i = mesh.morphTargetDictionary[name];
      if (i !== undefined) { mesh.morphTargetInfluences[i] = w; found = true; }
    }
    if (!found) throw new Error(`unknown morph target ${name}`);
  }
  render();
}

function reset() {
  for (const bone of joints.values()) bone.quaternion.identity();
  for (const mesh of morphMeshes) mesh.morphTargetInfluences.fill(0);
  render();
}

// Canvas pixel position of a joint (by name) or of a world point [x, y, z].
function project(what) {
  const world = typeof what === "string" ? jointWorld(what) : new THREE.Vector3(...what);
  const p = world.project(camera);
  return { x: (p.x + 1) / 2 * canvas.width, y: (1 - p.y) / 2 * canvas.height };
}

// The canvas as raw RGBA bytes, base64 (row 0 at the top): quick to move to a test or script.
function pixels() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const flipped = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, flipped);
  const rows = new Uint8Array(w * h * 4);
  for (let y = 0; y < h; y++) rows.set(flipped.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
  let bin = "";
  for (let i = 0; i < rows.length; i += 0x8000) bin += String.fromCharCode.apply(null, rows.subarray(i, i + 0x8000));
  return { width: w, height: h, rgba: btoa(bin) };
}

async function load() {
  const gltf = await new GLTFLoader().loadAsync(src);
  const root = gltf.scene;
  root.traverse((o) => {
    if (o.isBone) joints.set(o.name, o);
    if (o.isMesh) o.frustumCulled = false; // skinned bounds are rest-pose bounds
  });
  const body = root.getObjectByName("Body");
  if (!body) throw new Error("the avatar has no node named Body");
  body.traverse((o) => { if (o.isMesh && o.morphTargetDictionary) morphMeshes.push(o); });
  scene.add(root);
  resize();
  setView(currentView);
  const names = morphMeshes.length ? Object.keys(morphMeshes[0].morphTargetDictionary) : [];
  status.textContent = `${joints.size} joints, ${names.length} morph targets`;
  return { joints: [...joints.keys()], morphs: names };
}

const ready = load().catch((err) => {
  status.textContent = `error: ${err.message}`;
  throw err;
});

window.addEventListener("resize", () => { resize(); render(); });
window.viewer = {
  ready, setPose, setMorph: (n, w) => setMorphs({ [n]: w }), setMorphs, reset,
  setView, frameJoint, project, render,
  pixels };
