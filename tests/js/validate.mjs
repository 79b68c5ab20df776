// Validate glTF / GLB files with the Khronos glTF-Validator (npm package gltf-validator).
//
//   node tests/js/validate.mjs [--external] FILE...
//
// Prints one JSON array to stdout: the validator's report for each file, in order. Exits 0 when no
// file has an error or a warning, 1 when some file has, 2 when a file cannot be read or validated.
// camlie's own files are self-contained, so by default any external resource (a uri outside the
// file) is refused; with --external (for a user's scene that camlie added a camera to) relative
// URIs are read from the file's folder, and so checked as well.
// Install the validator first: npm ci --prefix tests/js

import { readFile } from "node:fs/promises";
import { basename, dirname, extname, resolve } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

const args = process.argv.slice(2);
const external = args.includes("--external");
const files = args.filter((arg) => arg !== "--external");
if (files.length === 0) {
  console.error("usage: node validate.mjs [--external] FILE...");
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
        external
          ? readFile(resolve(dirname(file), decodeURIComponent(uri))).then((bytes) => new Uint8Array(bytes))
          : Promise.reject(`external resource '${uri}' refused: the file must be self-contained`),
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
