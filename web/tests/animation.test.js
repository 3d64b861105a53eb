// Binding an animation's face channel onto an avatar's meshes (web/src/player/animation.js): by target
// name, one values array for the meshes laid out alike, played by three's AnimationMixer.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { AnimationMixer, BufferGeometry, Group, Mesh } from 'three';
import { bindAnimation } from '../src/player/animation.js';

function faceMesh(name, dictionary) {
  const mesh = new Mesh(new BufferGeometry());
  mesh.name = name;
  mesh.morphTargetDictionary = dictionary;
  mesh.morphTargetInfluences = Object.keys(dictionary).map(() => 0);
  return mesh;
}

function avatar() {
  const root = new Group();
  const body = new Group();
  body.name = 'Body';
  const meshes = {
    skin: faceMesh('skin', { a: 0, b: 1, c: 2 }),
    eyes: faceMesh('eyes', { a: 0, b: 1, c: 2 }),
    teeth: faceMesh('teeth', { c: 0, a: 1, b: 2 }), // the same targets in another order
    lashes: faceMesh('lashes', { b: 0 }), // fewer targets
    still: new Mesh(new BufferGeometry()), // no targets (the body no target moves)
  };
  body.add(...Object.values(meshes));
  root.add(body);
  return { root, meshes };
}

const CHANNEL = { node: 'Body', path: 'weights', interpolation: 'LINEAR', targetNames: ['a', 'b', 'c'],
  times: new Float32Array([0, 1]), values: new Float32Array([0.1, 0.2, 0.3, 0.5, 0.6, 0.7]) };
const ANIMATION = { name: 'mms', duration: 1, channels: [CHANNEL] };

test('face weights bind by target name; meshes laid out alike share one values array', () => {
  const { root, meshes } = avatar();
  const { clip, faceChannel, faceTargets } = bindAnimation(ANIMATION, root);
  assert.equal(faceChannel, true);
  assert.equal(faceTargets, 3 + 3 + 3 + 1);
  const byMesh = new Map(clip.tracks.map((t) => [t.name.split('.')[0], t]));
  assert.equal(byMesh.size, 4);
  const skin = byMesh.get(meshes.skin.uuid);
  assert.equal(skin.values, CHANNEL.values); // the channel's own layout: no copy
  assert.equal(byMesh.get(meshes.eyes.uuid).values, skin.values);
  assert.deepEqual([...byMesh.get(meshes.teeth.uuid).values].map((v) => +v.toFixed(6)), [0.3, 0.1, 0.2, 0.7, 0.5, 0.6]);
  assert.deepEqual([...byMesh.get(meshes.lashes.uuid).values].map((v) => +v.toFixed(6)), [0.2, 0.6]);
});

test('the mixer poses every face mesh from the shared arrays', () => {
  const { root, meshes } = avatar();
  const { clip } = bindAnimation(ANIMATION, root);
  const mixer = new AnimationMixer(root);
  mixer.clipAction(clip).play();
  mixer.setTime(0.5);
  const round = (xs) => xs.map((v) => +v.toFixed(6));
  assert.deepEqual(round(meshes.skin.morphTargetInfluences), [0.3, 0.4, 0.5]);
  assert.deepEqual(round(meshes.eyes.morphTargetInfluences), [0.3, 0.4, 0.5]);
  assert.deepEqual(round(meshes.teeth.morphTargetInfluences), [0.5, 0.3, 0.4]);
  assert.deepEqual(round(meshes.lashes.morphTargetInfluences), [0.4]);
  assert.deepEqual([...CHANNEL.values].map((v) => +v.toFixed(6)), [0.1, 0.2, 0.3, 0.5, 0.6, 0.7]); // not written
});
