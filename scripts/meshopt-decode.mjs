#!/usr/bin/env node
// Decode EXT_meshopt_compression streams with three.js's MeshoptDecoder (meshoptimizer's decoder), for
// the tests of converter/gltf/meshopt.py. stdin: JSON [{mode, count, size, data: base64}, ...];
// stdout: JSON [base64 of the decoded bytes | {error}, ...].
import { MeshoptDecoder } from "three/examples/jsm/libs/meshopt_decoder.module.js";

const chunks = [];
for await (const chunk of process.stdin) chunks.push(chunk);
const jobs = JSON.parse(Buffer.concat(chunks).toString("utf-8"));
await MeshoptDecoder.ready;
const out = jobs.map(({ mode, count, size, data }) => {
  const target = new Uint8Array(count * size);
  try {
    MeshoptDecoder.decodeGltfBuffer(target, count, size, new Uint8Array(Buffer.from(data, "base64")), mode, "NONE");
    return Buffer.from(target).toString("base64");
  } catch (err) {
    return { error: String(err) };
  }
});
process.stdout.write(JSON.stringify(out));
