// Runs the Khronos glTF-Validator on one .gltf/.glb file.
// Usage: node tools/validate_gltf.mjs FILE [--json]
// Prints a one-line summary (or the full report with --json); exits 1 when the report has errors.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
    console.error('usage: node tools/validate_gltf.mjs FILE [--json]');
    process.exit(2);
}
const data = new Uint8Array(await readFile(file));
const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
        readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
});
const issues = report.issues;
if (process.argv.includes('--json')) {
    console.log(JSON.stringify(report, null, 2));
} else {
    console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos`);
    for (const m of issues.messages.filter((m) => m.severity === 0).slice(0, 20)) {
        console.log(`  error ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
    }
}
process.exit(issues.numErrors > 0 ? 1 : 0);
