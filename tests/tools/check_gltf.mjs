// Validate binary glTF files with the Khronos glTF validator (npm `gltf-validator`).
// Usage: RIBBONFAB_NODE_PREFIX=<npm --prefix folder> node check_gltf.mjs FILE.glb...
// Prints each file's counts and every error; exits non-zero on any error (warnings shown).
import { createRequire } from "node:module";
import { readFileSync } from "node:fs";
import { join } from "node:path";

const prefix = process.env.RIBBONFAB_NODE_PREFIX;
if (!prefix) {
  console.error("set RIBBONFAB_NODE_PREFIX to the npm prefix that holds gltf-validator");
  process.exit(2);
}
const validator = createRequire(join(prefix, "resolve.js"))("gltf-validator");
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: node check_gltf.mjs FILE.glb...");
  process.exit(2);
}
let failed = 0;
for (const f of files) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(f)), {
    uri: f,
    maxIssues: 100,
    // A .glb from ribbonfab carries its buffer inside: any external reference is an error.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
  });
  const i = report.issues;
  const info = report.info || {};
  console.log(
    `${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos; ` +
      `${info.totalVertexCount} vertices, ${info.totalTriangleCount} triangles`
  );
  for (const m of i.messages) {
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? "error" : "warning"} ${m.code}: ${m.message} (${m.pointer || ""})`);
  }
  if (i.numErrors > 0) failed++;
}
process.exit(failed > 0 ? 1 : 0);
