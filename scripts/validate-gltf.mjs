#!/usr/bin/env node
// Validate a .glb/.gltf file with the Khronos glTF Validator; print its JSON report on stdout.
// Exit code: 0 = no errors, 1 = the file has errors, 2 = bad usage or unreadable file.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

const file = process.argv[2];
if (!file) {
  console.error("usage: node scripts/validate-gltf.mjs FILE.glb|FILE.gltf");
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (err) {
  console.error(`validate-gltf: cannot read ${file}: ${err.message}`);
  process.exit(2);
}

// External buffers/images of a .gltf are resolved next to the file.
const externalResourceFunction = (uri) =>
  fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b));

try {
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 1000,
    externalResourceFunction,
  });
  console.log(JSON.stringify(report, null, 2));
  process.exit(report.issues.numErrors > 0 ? 1 : 0);
} catch (err) {
  // The validator rejects when it cannot even detect the format.
  console.error(`validate-gltf: ${file}: ${err}`);
  process.exit(2);
}
