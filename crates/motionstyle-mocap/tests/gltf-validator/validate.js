// Usage: node validate.js VALIDATOR_DIR FILE...   (VALIDATOR_DIR holds node_modules/gltf-validator)
// Prints one JSON line per file: errors, warnings, infos, animation count and the first messages.
const path = require('path');
const fs = require('fs');
const validator = require(path.join(process.argv[2], 'node_modules', 'gltf-validator'));
(async () => {
  for (const file of process.argv.slice(3)) {
    const dir = path.dirname(file);
    const result = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      externalResourceFunction: (uri) =>
        new Promise((ok, fail) => fs.readFile(path.join(dir, decodeURIComponent(uri)), (e, d) => (e ? fail(e) : ok(new Uint8Array(d))))),
    });
    const i = result.issues;
    console.log(JSON.stringify({
      file, errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos,
      animations: (result.info || {}).animationCount,
      messages: i.messages.slice(0, 5).map((m) => `${m.severity} ${m.code} ${m.pointer || ''} ${m.message}`),
    }));
  }
})().catch((e) => { console.log(JSON.stringify({ errors: -1, messages: [String(e)] })); process.exit(1); });
