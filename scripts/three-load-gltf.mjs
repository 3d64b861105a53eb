#!/usr/bin/env node
// Load a .glb with three.js's GLTFLoader (MeshoptDecoder set, as a page would) in node and print its
// meshes' geometry as JSON: [{name, attributes: {NAME: base64 float32/int data}, index, morphs}].
// For the tests of converter/gltf (files without images: node has no image decoder).
import fs from "node:fs";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { MeshoptDecoder } from "three/examples/jsm/libs/meshopt_decoder.module.js";

const b64 = (array) => Buffer.from(array.buffer, array.byteOffset, array.byteLength).toString("base64");
const data = fs.readFileSync(process.argv[2]);
const loader = new GLTFLoader();
loader.setMeshoptDecoder(MeshoptDecoder);
loader.parse(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), "", (gltf) => {
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const g = o.geometry;
    const attributes = Object.fromEntries(Object.entries(g.attributes).map(([k, a]) => [k, b64(a.array)]));
    const morphs = (g.morphAttributes.position || []).map((a) => b64(a.array));
    meshes.push({ name: o.name, attributes, index: g.index ? b64(g.index.array) : null, morphs });
  });
  process.stdout.write(JSON.stringify(meshes));
}, (err) => {
  console.error(`three-load-gltf: ${err}`);
  process.exit(1);
});
