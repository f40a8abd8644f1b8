// The Khronos glTF validator on one file: prints its issues as JSON.
//   node tests/js/validate.js FILE.glb NODE_PREFIX   (NODE_PREFIX: where npm installed gltf-validator)
const fs = require('fs');
const validator = require(process.argv[3] + '/node_modules/gltf-validator');
validator.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])), {maxIssues: 500})
  .then((r) => { console.log(JSON.stringify(r.issues)); })
  .catch((e) => { console.error(String(e)); process.exit(1); });
