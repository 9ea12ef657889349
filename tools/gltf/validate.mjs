// Khronos' glTF-Validator (npm gltf-validator) on each file named: prints one JSON line per
// file ({"file", "errors", "warnings", "messages": [the errors' codes and pointers]}) and exits
// 1 when any file has an error. Run `npm ci` here first.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
  });
  const errors = report.issues.messages.filter((m) => m.severity === 0);
  failed ||= report.issues.numErrors > 0;
  console.log(JSON.stringify({
    file,
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    messages: errors.map((m) => `${m.code} ${m.pointer ?? ''}: ${m.message}`),
  }));
}
process.exit(failed ? 1 : 0);
