#!/usr/bin/env node
// Validates one .gltf or .glb with the Khronos glTF-Validator and prints a summary of its report.
// Usage: node validate.js FILE [--json]
// Exit status: 0 when the report has no errors and no warnings (infos and hints are fine), 1 when it
// has any, 2 when the file cannot be read or the validator cannot parse it at all.
'use strict';

const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const SEVERITY = ['error', 'warning', 'info', 'hint'];

function usage(message) {
  console.error(`validate.js: ${message}\nUsage: node validate.js FILE.gltf|FILE.glb [--json]`);
  process.exit(2);
}

async function main() {
  const args = process.argv.slice(2);
  const printJson = args.includes('--json');
  const files = args.filter((a) => a !== '--json');
  if (files.length !== 1) usage('expected exactly one file');
  const file = path.resolve(files[0]);

  let bytes;
  try {
    bytes = fs.readFileSync(file);
  } catch (error) {
    console.error(`${file}: cannot read: ${error.message}`);
    process.exit(2);
  }

  // External buffers (a .gltf's .bin) are resolved beside the file, so that a missing or short .bin
  // shows up as an error in the report rather than being skipped.
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (error, data) => {
          if (error) reject(error.toString());
          else resolve(new Uint8Array(data));
        });
      }),
  });

  if (printJson) console.log(JSON.stringify(report, null, 2));
  const issues = report.issues;
  console.log(`${file}: glTF-Validator ${report.validatorVersion}: ${issues.numErrors} errors, ` +
              `${issues.numWarnings} warnings, ${issues.numInfos} infos, ${issues.numHints} hints`);
  for (const message of issues.messages) {
    console.log(`  ${SEVERITY[message.severity] || message.severity} ${message.code}` +
                `${message.pointer ? ' at ' + message.pointer : ''}: ${message.message}`);
  }
  if (report.info) {
    const info = report.info;
    console.log(`  generator: ${info.generator || '-'}; ${info.totalVertexCount || 0} vertices, ` +
                `${info.totalTriangleCount || 0} triangles, ${info.animationCount || 0} animations, ` +
                `morph targets: ${info.hasMorphTargets ? 'yes' : 'no'}`);
  }
  process.exit(issues.numErrors > 0 || issues.numWarnings > 0 ? 1 : 0);
}

main().catch((error) => {
  console.error(`${process.argv[2]}: the validator could not process the file: ${error}`);
  process.exit(2);
});
