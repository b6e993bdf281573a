// The Khronos glTF-Validator (the npm package gltf-validator) on one file:
// prints its report's counts and its errors and warnings as one JSON line.
// `cargo xtask test` installs the package under target/gltf-validator/.
const fs = require('fs');
const validator = require('gltf-validator');
const path = process.argv[2];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(path)), { uri: path, maxIssues: 50 })
  .then((report) => {
    const i = report.issues;
    console.log(JSON.stringify({
      errors: i.numErrors,
      warnings: i.numWarnings,
      messages: i.messages
        .filter((m) => m.severity <= 1)
        .map((m) => `${m.code} ${m.pointer || ''}: ${m.message}`),
    }));
  })
  .catch((e) => {
    console.log(JSON.stringify({ errors: -1, warnings: 0, messages: [String(e)] }));
  });
