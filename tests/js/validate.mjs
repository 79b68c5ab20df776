// Validate glTF / GLB files with the Khronos glTF-Validator (npm package gltf-validator).
//
//   node tests/js/validate.mjs FILE...
//
// Prints one JSON array to stdout: the validator's report for each file, in order. Exits 0 when no
// file has an error or a warning, 1 when some file has, 2 when a file cannot be read or validated.
// camlie's files are self-contained, so any external resource (a uri outside the file) is refused.
// Install the validator first: npm ci --prefix tests/js

import { readFile } from "node:fs/promises";
import { basename, extname } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: node validate.mjs FILE...");
  process.exit(2);
}

const reports = [];
let status = 0;
for (const file of files) {
  try {
    const data = new Uint8Array(await readFile(file));
    const ext = extname(file).toLowerCase();
    const report = await validator.validateBytes(data, {
      uri: basename(file),
      format: ext === ".glb" ? "glb" : ext === ".gltf" ? "gltf" : undefined,
      maxIssues: 0,
      writeTimestamp: false,
      externalResourceFunction: (uri) =>
        Promise.reject(`external resource '${uri}' refused: the file must be self-contained`),
    });
    report.path = file;
    if (report.issues.numErrors > 0 || report.issues.numWarnings > 0) status = Math.max(status, 1);
    reports.push(report);
  } catch (error) {
    reports.push({ path: file, failure: String(error) });
    status = 2;
  }
}
process.stdout.write(JSON.stringify(reports, null, 1) + "\n");
process.exit(status);
