// Headless Chromium for the browser checks (viewer_check.mjs, view_check.mjs): what they need,
// found or skipped the same way, and one launch.
//
//   const { launch } = requireChromium(skip);   // skip(why) exits 77 when something is missing
//   const browser = await launch({ width, height });
//   ...
//   await browser.close();                      // also removes the temporary profile
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(import.meta.url);

// Debian's /usr/bin/chromium (or $CHROMIUM), playwright-core and three from tools/node_modules.
export function requireChromium(skip) {
  const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(chromiumPath)) skip(`${chromiumPath} not found (apt-get install chromium)`);
  let chromium;
  try { ({ chromium } = require('playwright-core')); } catch { skip('playwright-core not installed (npm install in tools/)'); }
  const threeDir = path.join(here, 'node_modules', 'three');
  if (!fs.existsSync(path.join(threeDir, 'build', 'three.module.min.js'))) skip('three not installed (npm install in tools/)');
  // A persistent context in a fresh profile, software WebGL, nothing in the background.
  const launch = async (viewport) => {
    const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-chromium-'));
    const browser = await chromium.launchPersistentContext(profile, {
      executablePath: chromiumPath,
      headless: true,
      viewport,
      args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking',
             '--disable-component-update', '--disable-sync', '--no-first-run',
             '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    });
    const close = browser.close.bind(browser);
    browser.close = async () => {
      try { await close(); } finally { fs.rmSync(profile, { recursive: true, force: true }); }
    };
    return browser;
  };
  return { launch, threeDir };
}
