// `mocap convert --onto` judged by the Khronos glTF-Validator and by three.js in headless
// Chromium, on real skinned characters:
//  - each humanoid character, given a new animation by `mocap convert CLIP.bvh --onto`, has no
//    validator finding that the character did not already have (same severity, code and JSON
//    pointer), so a clean character stays clean and a dirty one gets nothing new;
//  - three.js loads the output and plays the new animation (tools/viewer_check.mjs with
//    --animation: screenshots at 25% and 75% of it, the body on screen and moving);
//  - a character that is not a humanoid (the Fox) is refused, and nothing is written.
//
//   node tools/onto_check.mjs --mocap BIN --out DIR --clip CLIP.bvh [--make]
//     CHARACTER.glb[=MAP.json] ... [--refuse CHARACTER.glb ...]
//
// --make adds a character the project makes itself: CLIP retargeted onto mocap21 and exported
// by `mocap convert` (a clean file: it must stay at 0 findings).
//
// Exit 0 when all pass, 1 on a failure, 77 (skip) when the validator, the clip or every
// character is missing.
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync, spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const skip = (why) => { console.log(`onto check skipped: ${why}`); process.exit(77); };
let validateFile;
try {
  ({ validateFile } = await import('./validate.mjs'));
} catch (e) {
  skip(`validator not importable: ${e.message}`);
}

const args = process.argv.slice(2);
let mocap = null, out = '/tmp/mocap-onto-check', clip = null, make = false;
const characters = [], refuse = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--mocap') mocap = args[++i];
  else if (args[i] === '--out') out = args[++i];
  else if (args[i] === '--clip') clip = args[++i];
  else if (args[i] === '--refuse') refuse.push(args[++i]);
  else if (args[i] === '--make') make = true;
  else {
    const [file, map] = args[i].split('=');
    characters.push({ file, map });
  }
}
if (!mocap) { console.error('--mocap BIN is required'); process.exit(2); }
if (!clip || !fs.existsSync(clip)) skip(`clip ${clip} not found (shared data absent?)`);
fs.mkdirSync(out, { recursive: true });
if (make) {
  const canonical = path.join(out, 'made_mocap21.bvh'), made = path.join(out, 'made.glb');
  execFileSync(mocap, ['retarget', clip, canonical, '--quiet'], { stdio: 'inherit' });
  execFileSync(mocap, ['convert', canonical, '-o', made, '--quiet'], { stdio: 'inherit' });
  characters.unshift({ file: made });
}
const present = characters.filter((c) => fs.existsSync(c.file));
if (present.length === 0) skip('no character found (shared data absent?)');

const animation = 'onto-check';
let failed = 0;
const outputs = [];
for (const c of present) {
  const stem = path.basename(c.file, '.glb');
  const glb = path.join(out, `${stem}_onto.glb`);
  const problems = [];
  try {
    execFileSync(mocap, ['convert', clip, '--onto', c.file, ...(c.map ? ['--onto-map', c.map] : []),
                         '--animation', animation, '-o', glb, '--quiet'], { stdio: ['ignore', 'ignore', 'pipe'] });
  } catch (e) {
    problems.push(`mocap convert --onto failed: ${String(e.stderr || e.message).trim()}`);
  }
  let summary = '';
  if (problems.length === 0) {
    const before = await validateFile(c.file);
    const after = await validateFile(glb);
    const had = new Map();
    for (const f of before.findings) had.set(f, (had.get(f) || 0) + 1);
    const added = [];
    for (const f of after.findings) {
      if (had.get(f)) had.set(f, had.get(f) - 1);
      else added.push(f);
    }
    if (added.length) problems.push(`${added.length} new validator findings: ${added.slice(0, 5).join('; ')}`);
    summary = `input ${before.errors}/${before.warnings}/${before.infos}/${before.hints}, output ` +
              `${after.errors}/${after.warnings}/${after.infos}/${after.hints} (errors/warnings/infos/hints)`;
    outputs.push(glb);
  }
  console.log(`${problems.length ? 'FAIL' : 'ok  '} ${c.file}${c.map ? ` (map ${path.basename(c.map)})` : ''}: ${summary}`);
  for (const p of problems) console.log('       ' + p);
  if (problems.length) failed++;
}
for (const file of refuse) {
  if (!fs.existsSync(file)) continue;
  const glb = path.join(out, `${path.basename(file, '.glb')}_refused.glb`);
  fs.rmSync(glb, { force: true });
  const r = spawnSync(mocap, ['convert', clip, '--onto', file, '-o', glb], { encoding: 'utf8' });
  const ok = r.status === 1 && !fs.existsSync(glb) && r.stderr.includes(file);
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${file} refused (exit ${r.status}): ${r.stderr.trim().slice(0, 160)}`);
  if (!ok) failed++;
}
if (outputs.length) {
  const v = spawnSync(process.execPath, [path.join(here, 'viewer_check.mjs'), '--out', path.join(out, 'viewer'),
                                         '--animation', animation, ...outputs], { encoding: 'utf8' });
  process.stdout.write(v.stdout);
  if (v.status === 77) console.log('(three.js check skipped)');
  else if (v.status !== 0) failed++;
}
console.log(`onto check: ${failed ? `${failed} failed` : 'all passed'}; files in ${out}`);
process.exit(failed ? 1 : 0);
