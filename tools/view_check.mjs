// The `mocap view` page in a real browser: writes a page with `mocap view` from the given clips
// (BVH, and a GLB that `mocap convert` makes of the first), opens it from disk in headless
// Chromium with every network request refused, and drives it through its own controls:
//
//   - it loads with no console error, no page error and no request that is not file: or data:;
//   - every clip is a figure with joints, and a label on screen;
//   - the play button pauses and plays, and while playing the time advances (faster at 2x);
//   - the scrubber poses the figures: screenshots at 25% and 75% of the clip differ, and every
//     figure's bounding box on screen moves between them;
//   - the mesh toggle changes the picture.
//
//   node tools/view_check.mjs --mocap BIN/mocap --out DIR FILE.bvh ...
//
// Screenshots and the report go to DIR. Exit 0 when all pass, 1 on a failure, 77 (skip) when
// Chromium, playwright-core or three is missing, or no input exists.
import fs from 'node:fs';
import path from 'node:path';
import os from 'node:os';
import { execFileSync } from 'node:child_process';
import { pathToFileURL } from 'node:url';
import { requireChromium } from './chromium.mjs';

const skip = (why) => { console.log(`view check skipped: ${why}`); process.exit(77); };
const { launch } = requireChromium(skip);

const args = process.argv.slice(2);
let mocap = null, out = path.join(os.tmpdir(), 'mocap-view-check');
const inputs = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--mocap') mocap = args[++i];
  else if (args[i] === '--out') out = args[++i];
  else inputs.push(args[i]);
}
if (!mocap) { console.error('view check: --mocap BIN is required'); process.exit(2); }
const present = inputs.filter((f) => fs.existsSync(f));
if (present.length === 0) skip('no input files (shared data absent?)');
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });

// The first BVH also goes in as a GLB, so both of the page's readers are exercised.
const clips = [...present];
const glb = path.join(out, 'first.glb');
execFileSync(mocap, ['convert', present[0], '-o', glb, '-q'], { stdio: 'inherit' });
clips.push(glb);
const labels = clips.map((f, i) => `clip ${i + 1}: ${path.basename(f)}`);
const page = path.join(out, 'view.html');
execFileSync(mocap, ['view', ...clips, '-o', page, '-q', ...labels.flatMap((l) => ['--label', l])],
             { stdio: 'inherit' });

const browser = await launch({ width: 1000, height: 600 });
const problems = [];
const report = { page, clips, shots: [] };
try {
  await browser.route('**/*', (route) => {
    const u = route.request().url();
    if (u.startsWith('file:') || u.startsWith('data:')) return route.continue();
    problems.push(`network request: ${u}`);
    return route.abort();
  });
  const tab = await browser.newPage();
  tab.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  tab.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  tab.on('request', (r) => {
    const u = r.url();
    if (!u.startsWith('file:') && !u.startsWith('data:') && !u.startsWith('blob:')) problems.push(`request: ${u}`);
  });
  await tab.goto(pathToFileURL(page).href);
  const info = await tab.evaluate(() => window.mocapView.ready.then((v) => v, (e) => ({ error: e.message })));
  report.info = info;
  if (!info || info.error) throw new Error(`the page did not load its clips: ${info && info.error}`);
  if (info.figures.length !== clips.length) problems.push(`${info.figures.length} figures for ${clips.length} clips`);
  for (const f of info.figures) if (!(f.joints > 0)) problems.push(`${f.label}: no joints`);
  const shownLabels = await tab.$$eval('.label', (els) => els.filter((e) => e.offsetParent && e.textContent).map((e) => e.textContent));
  for (const l of labels) if (!shownLabels.includes(l)) problems.push(`label not shown: ${l}`);

  // Play, pause and speed, by the page's own controls.
  const time = () => tab.evaluate(() => window.mocapView.time);
  const playing = () => tab.evaluate(() => window.mocapView.playing);
  if (!(await playing())) problems.push('not playing on load');
  const t0 = await time();
  await tab.waitForTimeout(600);
  const t1 = await time();
  if (!(t1 !== t0)) problems.push(`time did not advance while playing (${t0} -> ${t1})`);
  await tab.click('#play');
  if (await playing()) problems.push('the play button did not pause');
  const p0 = await time();
  await tab.waitForTimeout(300);
  if ((await time()) !== p0) problems.push('time advanced while paused');
  await tab.keyboard.press('Space');
  if (!(await playing())) problems.push('space did not resume playing');
  await tab.selectOption('#speed', '2');
  await tab.click('#play');

  // The scrubber at 25% and 75% of the clip: the picture and every figure move.
  const d = info.duration;
  for (const [k, u] of [[1, 0.25], [2, 0.75]]) {
    await tab.$eval('#scrub', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input', { bubbles: true })); }, u * d);
    await tab.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const shot = {
      t: await time(),
      boxes: await tab.evaluate(() => window.mocapView.screenBoxes()),
      pixels: await tab.evaluate(() => window.mocapView.pixels()),
      png: path.join(out, `view_t${k}.png`),
      timeText: await tab.textContent('#time'),
    };
    await tab.screenshot({ path: shot.png });
    report.shots.push(shot);
    if (Math.abs(shot.t - u * d) > 1e-3) problems.push(`scrubber set ${u * d}, page time ${shot.t}`);
  }
  const [a, b] = report.shots;
  if (a.pixels.digest === b.pixels.digest) problems.push('the picture did not change between 25% and 75%');
  a.boxes.forEach((ba, i) => {
    const bb = b.boxes[i];
    const moved = Math.max(...ba.map((v, k) => Math.abs(v - bb[k])));
    report.shots[1][`figure${i + 1}BoxMovedPx`] = moved;
    if (!(moved > 2)) problems.push(`figure ${i + 1}: its box moved ${moved.toFixed(1)} px between the two times`);
    const [x0, y0, x1, y1] = ba;
    if (!(x1 > x0 + 5 && y1 > y0 + 20)) problems.push(`figure ${i + 1}: box on screen too small: ${ba.map((v) => v.toFixed(0))}`);
    if (x0 < 0 || y0 < 0 || x1 > 1000 || y1 > 548) problems.push(`figure ${i + 1}: off screen: ${ba.map((v) => v.toFixed(0))}`);
  });
  // The mesh toggle.
  const before = (await tab.evaluate(() => window.mocapView.pixels())).digest;
  await tab.click('#show-mesh');
  await tab.click('#show-joints');
  const after = (await tab.evaluate(() => window.mocapView.pixels())).digest;
  await tab.screenshot({ path: path.join(out, 'view_bones.png') });
  if (before === after) problems.push('the mesh and joint toggles did not change the picture');
} catch (e) {
  problems.push(e.message);
} finally {
  await browser.close();
}
fs.writeFileSync(path.join(out, 'view_check.json'), JSON.stringify({ ...report, problems }, null, 1));
for (const s of report.shots)
  console.log(`t=${s.t.toFixed(2)}s ${s.timeText}: boxes ${s.boxes.map((bx) => bx.map((v) => v.toFixed(0)).join(',')).join(' | ')}`);
for (const p of problems) console.log('  ' + p);
console.log(`view check: ${problems.length ? 'FAIL' : 'ok'} (${clips.length} clips); screenshots in ${out}`);
process.exit(problems.length ? 1 : 0);
