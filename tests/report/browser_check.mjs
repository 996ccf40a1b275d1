// Opens a popslam report in headless Chromium (playwright-core driving
// Debian's /usr/bin/chromium) and checks what a user would see:
//  - the viewer signals ready (window.__popslamReady) with no console error
//    and no page error;
//  - the 3D map's canvas is not blank: in a screenshot of it, the share of
//    pixels away from the background colour and the luminance spread are
//    above bounds (below);
//  - every uPlot plot drew each of its series;
//  - the layer toggles and a keyframe click work.
// Usage: [POPSLAM_NODE_MODULES=web/node_modules] node browser_check.mjs REPORT.html SCREENSHOT.png
//          [expected plots, comma-separated] [text a visible note must contain]
// Prints one line of figures (open time, canvas coverage) and exits 1 on a failed check.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [report, screenshot, expected = 'topview,ate,rpe,timings,graph,tracking', expectedNote = ''] = process.argv.slice(2);
// playwright-core from web/node_modules (web/package-lock.json pins it).
const modules = process.env.POPSLAM_NODE_MODULES || path.join(path.dirname(new URL(import.meta.url).pathname), '../../web/node_modules');
const { chromium } = createRequire(path.resolve(modules, 'noop.js'))('playwright-core');
if (!report || !screenshot) {
  console.error('usage: node browser_check.mjs REPORT.html SCREENSHOT.png [plots]');
  process.exit(2);
}
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };

// A fresh profile each time: nothing cached, nothing from an earlier run.
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'popslam-chromium-'));
const browser = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.POPSLAM_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 900 },
  // WebGL without a GPU: SwiftShader through ANGLE (Chromium no longer falls
  // back to it silently). No network services of the browser's own; /tmp
  // instead of /dev/shm, which containers keep small.
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
         '--disable-sync', '--disable-dev-shm-usage'],
});
try {
  const page = browser.pages()[0] || await browser.newPage();
  const errors = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  page.on('request', (r) => { const u = r.url(); if (!u.startsWith('file:') && !u.startsWith('data:') && !u.startsWith('blob:')) requests.push(u); });

  const t0 = Date.now();
  await page.goto(pathToFileURL(path.resolve(report)).href);
  await page.waitForFunction(() => window.__popslamReady || window.__popslamError, null, { timeout: 60000 });
  const openMs = Date.now() - t0;
  const state = await page.evaluate(() => ({ readyMs: window.__popslamReadyMs, loaderMs: window.__popslamLoaderMs, error: window.__popslamError || null, plots: window.__popslamPlots, viewer: window.__popslamViewer }));
  check(!state.error, 'the viewer failed: ' + state.error);
  check(errors.length === 0, 'console/page errors: ' + errors.join(' | '));
  check(requests.length === 0, 'the report fetched from the network: ' + requests.join(' '));

  // The canvas: screenshot, decoded in the page (a 2D canvas reads the PNG).
  const canvas = page.locator('#map');
  const png = await canvas.screenshot();
  fs.mkdirSync(path.dirname(screenshot), { recursive: true });
  fs.writeFileSync(screenshot, png);
  const px = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    // The background is the scene's clear colour 0xf4f4f0 (viewer.js).
    let off = 0, sum = 0, sum2 = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0xf4) + Math.abs(d[i + 1] - 0xf4) + Math.abs(d[i + 2] - 0xf0) > 24) ++off;
      const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      sum += y; sum2 += y * y;
    }
    const mean = sum / n;
    return { width: c.width, height: c.height, offBackground: off / n, lumaStd: Math.sqrt(Math.max(0, sum2 / n - mean * mean)) };
  }, png.toString('base64'));
  // Bounds: the example room fills a good part of the default view with
  // planes (alpha 0.55 over the background) and the cloud; a blank or
  // background-only canvas gives 0 and 0. 5 % of the pixels and a
  // luminance spread of 8 grey levels are far below what the room gives
  // (printed below) and far above a canvas with only the grid lines.
  check(px.width > 100 && px.height > 100, `canvas too small: ${px.width}x${px.height}`);
  check(px.offBackground > 0.05, `canvas nearly blank: ${(100 * px.offBackground).toFixed(1)} % of pixels off the background`);
  check(px.lumaStd > 8, `canvas nearly uniform: luminance std ${px.lumaStd.toFixed(1)}`);

  // Plots: each expected one exists and every series drew a path.
  const plots = state.plots || [];
  for (const name of expected.split(',').filter(Boolean)) {
    const p = plots.find((q) => q.name === name);
    check(!!p, 'no plot ' + name);
    if (!p) continue;
    check(p.series > 0 && p.drawn === p.series, `plot ${name}: ${p.drawn} of ${p.series} series drawn`);
    check(p.points > 1, `plot ${name}: ${p.points} points`);
  }

  // Layer toggle: hiding every layer leaves the background only.
  const before = await canvas.screenshot();
  await page.evaluate(() => { for (const cb of document.querySelectorAll('#layers input')) if (cb.checked) cb.click(); });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const after = await canvas.screenshot();
  check(!before.equals(after), 'hiding the layers did not change the map');
  await page.evaluate(() => { for (const cb of document.querySelectorAll('#layers input')) if (!cb.checked) cb.click(); });

  // A keyframe picked from the strip shows its images in the map's panel.
  const cards = await page.locator('figure.kf').count();
  if (cards > 0) {
    await page.locator('figure.kf').first().click();
    const shown = await page.locator('#keyframe-images img').count();
    check(shown > 0, 'a keyframe click showed no image');
  }
  const notes = await page.locator('.note').allTextContents();
  if (expectedNote) {
    check(notes.some((n) => n.includes(expectedNote)), `no note saying "${expectedNote}"`);
    check(await page.locator('#notes').isVisible(), 'the notes are not visible');
  } else {
    check(notes.length === 0, 'unexpected notes: ' + notes.join(' | '));
  }
  console.log(`report ${path.basename(report)}: ${(fs.statSync(report).size / 1e6).toFixed(2)} MB, open ${openMs} ms (page: modules linked at ${Math.round(state.loaderMs)} ms, ready at ${Math.round(state.readyMs)} ms), ` +
    `canvas ${px.width}x${px.height} ${(100 * px.offBackground).toFixed(1)} % off background, luminance std ${px.lumaStd.toFixed(1)}, ` +
    `plots ${plots.map((p) => p.name + ':' + p.drawn + '/' + p.series).join(' ')}, ${cards} keyframe cards, ` +
    `webgl ${state.viewer && state.viewer.webgl}, notes: ${notes.length ? notes.join(' | ') : 'none'}`);
} finally {
  await browser.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
if (failures.length) {
  for (const f of failures) console.error('FAIL: ' + f);
  process.exit(1);
}
