// A real viewer as oracle: three.js's GLTFLoader in headless Chromium loads each exported
// .glb, plays its first animation, renders it at 25% and 75% of its duration (the camera
// centred on the body each time, at one distance), saves both screenshots, and checks the
// character is on screen (at least 0.3% of the pixels are body, not the whole frame) and moved
// (at least 5% of its pixels differ between the two times).
//
//   node tools/viewer_check.mjs [--exporter TOOL --out DIR] [--animation NAME] FILE.bvh|FILE.glb ...
//
// --animation plays the animation of that name (a character given a new one by `--onto`)
// instead of the first.
//
// Serves tools/viewer.html and three from tools/node_modules on 127.0.0.1 (a random port),
// drives /usr/bin/chromium (or $CHROMIUM) through playwright-core. Exit 0 when all pass, 1 on
// a failure, 77 (skip) when Chromium, playwright-core or three is missing.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import os from 'node:os';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { requireChromium } from './chromium.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const skip = (why) => { console.log(`viewer check skipped: ${why}`); process.exit(77); };
const { launch, threeDir } = requireChromium(skip);

const args = process.argv.slice(2);
let exporter = null, animation = null, out = path.join(os.tmpdir(), 'mocap-viewer-check');
const inputs = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--exporter') exporter = args[++i];
  else if (args[i] === '--out') out = args[++i];
  else if (args[i] === '--animation') animation = args[++i];
  else inputs.push(args[i]);
}
fs.mkdirSync(out, { recursive: true });
const files = [];
for (const [i, f] of inputs.entries()) {
  if (!fs.existsSync(f)) continue;
  if (f.endsWith('.bvh')) {
    if (!exporter) { console.error(`${f}: a .bvh input needs --exporter`); process.exit(2); }
    const glb = path.join(out, `${i}_${path.basename(f, '.bvh')}.glb`);
    execFileSync(exporter, [glb, f], { stdio: 'inherit' });
    files.push(glb);
  } else {
    files.push(f);
  }
}
if (files.length === 0) skip('no input files (shared data absent?)');

// A minimal static server: /view.html, /three/..., /files/<basename>.
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary',
                '.gltf': 'model/gltf+json', '.bin': 'application/octet-stream' };
const served = new Map(files.map((f) => [path.basename(f), path.resolve(f)]));
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  let file = null;
  if (url === '/favicon.ico') { res.writeHead(204); res.end(); return; }
  if (url === '/view.html') file = path.join(here, 'viewer.html');
  else if (url.startsWith('/three/')) file = path.join(threeDir, path.normalize(url.slice(7)));
  else if (url.startsWith('/files/')) file = served.get(url.slice(7));
  if (!file || !file.startsWith(url.startsWith('/three/') ? threeDir : '/') || !fs.existsSync(file)) {
    res.writeHead(404); res.end(); return;
  }
  res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const port = server.address().port;

const browser = await launch({ width: 640, height: 480 });
let failed = 0;
try {
  for (const f of files) {
    const page = await browser.newPage();
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    await page.goto(`http://127.0.0.1:${port}/view.html?file=/files/${encodeURIComponent(path.basename(f))}` +
                    (animation !== null ? `&animation=${encodeURIComponent(animation)}` : ''));
    const info = await page.evaluate(() => window.viewerReady);
    const err = await page.evaluate(() => window.viewerError);
    const stem = path.join(out, path.basename(f).replace(/\.gl(b|tf)$/, ''));
    const report = { file: f, info, shots: [] };
    if (!info) {
      problems.push(`GLTFLoader failed: ${err}`);
    } else {
      if (info.animations.length === 0) problems.push('no animation');
      if (info.skinned === 0) problems.push('no skinned mesh');
      const d = info.playedDuration;
      for (const [k, t] of [[1, 0.25 * d], [2, 0.75 * d]]) {
        const s = await page.evaluate((tt) => window.renderAt(tt), t);
        const png = `${stem}_t${k}.png`;
        await page.screenshot({ path: png });
        report.shots.push({ png, ...s });
        if (s.fraction < 0.003) problems.push(`t=${t.toFixed(2)}s: body covers only ${(100 * s.fraction).toFixed(2)}% of the frame`);
        const [x0, y0, x1, y1] = s.bbox;
        if (x0 <= 0 && y0 <= 0 && x1 >= 639 && y1 >= 479) problems.push(`t=${t.toFixed(2)}s: body fills the whole frame`);
      }
      const moved = report.shots[1].changedFromPrevious;
      const [a, b] = report.shots.map((s) => s.bodyCentre);
      report.bodyTravel = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
      if (!(moved > 0.05 * Math.min(report.shots[0].covered, report.shots[1].covered)))
        problems.push(`only ${moved} body pixels changed between the two times`);
    }
    const summary = report.shots.map((s) => `t=${s.t.toFixed(2)}s ${(100 * s.fraction).toFixed(1)}% bbox ${s.bbox.join(',')}`).join('; ');
    console.log(`${problems.length ? 'FAIL' : 'ok  '} ${f}: ${info ? `${info.bones} bones, ${info.animations.length} animations, ` : ''}` +
                `${summary}${report.shots[1] ? `; changed ${report.shots[1].changedFromPrevious} px, ` +
                `body centre moved ${report.bodyTravel.toFixed(2)} m` : ''}`);
    for (const p of problems) console.log('       ' + p);
    if (problems.length) failed++;
    fs.writeFileSync(`${stem}_viewer.json`, JSON.stringify({ ...report, problems }, null, 1));
    await page.close();
  }
} finally {
  await browser.close();
  server.close();
}
console.log(`viewer check: ${files.length - failed}/${files.length} passed; screenshots in ${out}`);
process.exit(failed ? 1 : 0);
