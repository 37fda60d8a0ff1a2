// Runs the Khronos glTF-Validator (npm gltf-validator) over glTF files and reports the
// findings of each: errors, warnings, infos, hints, and the first messages.
//
//   node tools/validate.mjs [--json] [--allow-warnings] FILE.glb|FILE.gltf ...
//   node tools/validate.mjs --exporter TOOL --out DIR [--bandai DIR --bandai-sample N] INPUT...
//
// With --exporter, every INPUT (.bvh file, or folder searched recursively) is first exported
// by TOOL (usage: TOOL OUT IN.bvh) to DIR as .glb, and every fourth also as .gltf + .bin, then
// validated; --bandai adds N clips of that folder taken evenly in sorted order. Exit status:
// 0 when every file has 0 errors and 0 warnings (errors only with --allow-warnings), 1
// otherwise, 77 (skip) when the validator package is not installed.
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
let validator;
try {
  validator = require('gltf-validator');
} catch {
  console.log('gltf-validator not installed (run npm install in tools/): skipped');
  process.exit(77);
}

function bvhUnder(p) {
  if (!fs.existsSync(p)) return [];
  if (fs.statSync(p).isFile()) return p.endsWith('.bvh') ? [p] : [];
  return fs.readdirSync(p).sort().flatMap((n) => bvhUnder(path.join(p, n)));
}

function parseArgs(argv) {
  const o = { inputs: [], json: false, allowWarnings: false, bandaiSample: 0 };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--json') o.json = true;
    else if (a === '--allow-warnings') o.allowWarnings = true;
    else if (a === '--exporter') o.exporter = argv[++i];
    else if (a === '--out') o.out = argv[++i];
    else if (a === '--bandai') o.bandai = argv[++i];
    else if (a === '--bandai-sample') o.bandaiSample = Number(argv[++i]);
    else o.inputs.push(a);
  }
  return o;
}

export async function validateFile(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const is = report.issues;
  const sev = ['error', 'warning', 'info', 'hint'];
  const codes = {};
  for (const m of is.messages) {
    const k = `${sev[m.severity] ?? m.severity}:${m.code}`;
    codes[k] = (codes[k] || 0) + 1;
  }
  return {
    codes,
    file,
    errors: is.numErrors,
    warnings: is.numWarnings,
    infos: is.numInfos,
    hints: is.numHints,
    messages: is.messages.slice(0, 8).map((m) => `${m.code} ${m.pointer ?? ''} ${m.message}`),
    // Every finding as severity:code pointer, for comparing one file's findings with another's.
    findings: is.messages.map((m) => `${sev[m.severity] ?? m.severity}:${m.code} ${m.pointer ?? ''}`),
  };
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  let files = [];
  if (o.exporter) {
    let bvhs = o.inputs.flatMap(bvhUnder);
    if (o.bandai && o.bandaiSample > 0) {
      const all = bvhUnder(o.bandai);
      const step = Math.max(1, Math.floor(all.length / o.bandaiSample));
      bvhs = bvhs.concat(all.filter((_, i) => i % step === 0).slice(0, o.bandaiSample));
    }
    if (bvhs.length === 0) {
      console.log('no BVH input found (shared data absent?): skipped');
      process.exit(77);
    }
    fs.mkdirSync(o.out, { recursive: true });
    bvhs.forEach((bvh, i) => {
      const stem = path.join(o.out, `${i}_${path.basename(bvh, '.bvh')}`);
      for (const ext of i % 4 === 0 ? ['.glb', '.gltf'] : ['.glb']) {
        try {
          execFileSync(o.exporter, [stem + ext, bvh], { stdio: ['ignore', 'ignore', 'pipe'] });
          files.push(stem + ext);
        } catch (e) {
          files.push({ file: stem + ext, exportError: String(e.stderr || e.message).trim() });
        }
      }
    });
  } else {
    files = o.inputs;
  }
  const results = [];
  for (const f of files) {
    if (typeof f === 'object') {
      results.push({ file: f.file, errors: 1, warnings: 0, infos: 0, hints: 0,
                     messages: ['EXPORT_FAILED ' + f.exportError] });
      continue;
    }
    try {
      results.push(await validateFile(f));
    } catch (e) {
      results.push({ file: f, errors: 1, warnings: 0, infos: 0, hints: 0,
                     messages: ['VALIDATOR_REJECTED ' + String(e)] });
    }
  }
  const bad = (r) => r.errors > 0 || (!o.allowWarnings && r.warnings > 0);
  const sum = (k) => results.reduce((s, r) => s + r[k], 0);
  if (o.json) {
    console.log(JSON.stringify({ validator: validator.version(), files: results }, null, 1));
  } else {
    for (const r of results) {
      console.log(`${bad(r) ? 'FAIL' : 'ok  '} ${r.errors} errors ${r.warnings} warnings ` +
                  `${r.infos} infos ${r.hints} hints  ${r.file}`);
      if (bad(r) || r.infos > 0) for (const m of r.messages) console.log('       ' + m);
    }
    console.log(`glTF-Validator ${validator.version()}: ${results.length} files, ` +
                `${sum('errors')} errors, ${sum('warnings')} warnings, ${sum('infos')} infos, ` +
                `${sum('hints')} hints`);
  }
  process.exit(results.some(bad) ? 1 : 0);
}

if (import.meta.url === `file://${process.argv[1]}`) main();
