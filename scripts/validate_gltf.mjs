// Checks glTF files with the Khronos glTF Validator (npm package gltf-validator).
// Usage: node scripts/validate_gltf.mjs MODULES_DIR FILE.glb|FILE.gltf ...
//   MODULES_DIR: the folder whose node_modules holds gltf-validator (scripts/validate-gltf.sh
//   installs it). Prints one line per file with the issue counts and every error and warning;
//   exits 1 if any file has an error (warnings are reported, not fatal), 2 on a usage fault.
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import path from 'node:path';

const [modules, ...files] = process.argv.slice(2);
if (!modules || files.length === 0) {
  console.error('usage: node validate_gltf.mjs MODULES_DIR FILE...');
  process.exit(2);
}
const validator = createRequire(path.join(path.resolve(modules), 'package.json'))('gltf-validator');

let filesWithErrors = 0;
for (const file of files) {
  const bytes = new Uint8Array(await readFile(file));
  // Resources a .gltf names are read from its own folder only.
  const readResource = async (uri) =>
    new Uint8Array(await readFile(path.join(path.dirname(file), decodeURIComponent(uri))));
  const result = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // report every issue
    externalResourceFunction: readResource,
  });
  const { numErrors, numWarnings, numInfos, numHints, messages } = result.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ` +
    `${numHints} hints (gltf-validator ${result.validatorVersion})`);
  for (const issue of messages) {
    if (issue.severity > 1) continue; // 0 error, 1 warning, 2 info, 3 hint
    const kind = issue.severity === 0 ? 'error' : 'warning';
    console.log(`  ${kind} ${issue.code} at ${issue.pointer ?? '(file)'}: ${issue.message}`);
  }
  if (numErrors > 0) filesWithErrors += 1;
}
if (filesWithErrors > 0) {
  console.log(`${filesWithErrors} of ${files.length} files have errors`);
  process.exit(1);
}
console.log(`all ${files.length} files pass the Khronos glTF Validator`);
