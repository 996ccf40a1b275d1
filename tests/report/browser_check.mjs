// Opens a popslam report in headless Chromium (playwright-core driving
// Debian's /usr/bin/chromium) and checks what a user would see:
//  - the viewer signals ready (window.__popslamReady) with no console error
//    and no page error;
//  - the 3D map's canvas is not blank: in a screenshot of it, the share of
//    pixels away from the background colour and the luminance spread are
//    above bounds (below);
//  - every uPlot plot drew each of its series;
//  - the layer toggles and a keyframe click work;
//  - the strip draws one SVG line per selected edge of its keyframes (at
//    least MIN_EDGES), which its checkbox hides;
//  - a keyframe picked in the strip, or its camera clicked in the map, is
//    selected and the view flies to it: the eye moves, ends at the follow
//    distance from that keyframe with the keyframe in front of it (the
//    strip's pick, from the overview: nearer it than it started).
// Usage: [POPSLAM_NODE_MODULES=web/node_modules] node browser_check.mjs REPORT.html SCREENSHOT.png
//          [expected plots, comma-separated] [text a visible note must contain] [MIN_EDGES, 1]
// Prints one line of figures (open time, canvas coverage) and exits 1 on a failed check.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [report, screenshot, expected = 'topview,ate,rpe,timings,graph,tracking', expectedNote = '', minEdgesArg = '1'] = process.argv.slice(2);
const minEdges = Number(minEdgesArg);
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
  await page.evaluate(() => { for (const cb of document.querySelectorAll('#layers input[data-layer]')) if (cb.checked) cb.click(); });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const after = await canvas.screenshot();
  check(!before.equals(after), 'hiding the layers did not change the map');
  await page.evaluate(() => { for (const cb of document.querySelectorAll('#layers input[data-layer]')) if (!cb.checked) cb.click(); });

  // The strip's edges: one line per edge of the keyframes with a card, as
  // many as the data has; the checkbox hides them.
  const edgeData = await page.evaluate(() => {
    const d = JSON.parse(document.getElementById('popslam-data').textContent);
    let lines = 0;
    for (const k of Object.keys(d.thumbs)) if (d.edges && d.edges[k]) lines += d.edges[k].lines.length;
    return lines;
  });
  const edgeLines = await page.locator('#strip svg.edges line').count();
  check(edgeLines === edgeData, `the strip drew ${edgeLines} edge lines of the data's ${edgeData}`);
  check(edgeLines >= minEdges, `${edgeLines} edge lines in the strip, expected at least ${minEdges}`);
  if (edgeLines > 0) {
    const toggle = page.locator('#strip-overlays input[data-overlay="edges"]');
    await toggle.click();
    check(!(await page.locator('#strip svg.edges').first().isVisible()), 'unchecking "selected edges" left the edges visible');
    await toggle.click();
    check(await page.locator('#strip svg.edges').first().isVisible(), 'checking "selected edges" again did not show them');
  }

  // A keyframe picked from the strip shows its images in the map's panel and
  // the view flies to it.
  const view = () => page.evaluate(() => window.__popslamView.view());
  const settled = () => page.waitForFunction(() => !window.__popslamView.view().moving, null, { timeout: 10000 });
  const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  // The keyframe is ahead: the eye-to-keyframe direction within 60 deg of the view direction.
  const ahead = (v) => {
    const d = v.target.map((x, i) => x - v.position[i]), kf = v.keyframe.map((x, i) => x - v.position[i]);
    return (d[0] * kf[0] + d[1] * kf[1] + d[2] * kf[2]) > 0.5 * Math.hypot(...d) * Math.hypot(...kf);
  };
  // The flight's end: the eye moved, at the follow distance, the keyframe ahead.
  const followed = (before, after, what) => {
    const d1 = dist(after.position, after.keyframe);
    check(dist(before.position, after.position) > 0.01, `the view did not move to the ${what}`);
    check(Math.abs(d1 - after.eyeOffset) < 0.05 * after.eyeOffset, `the eye ended ${d1.toFixed(2)} m from the ${what}, not ${after.eyeOffset.toFixed(2)}`);
    check(ahead(after), `the ${what} is not ahead of the view`);
  };
  let flights = '';
  const cards = await page.locator('figure.kf').count();
  if (cards > 0) {
    const card = page.locator('figure.kf').last();
    const k = Number(await card.getAttribute('data-keyframe'));
    const before = await view();
    await card.click();
    const shown = await page.locator('#keyframe-images img').count();
    check(shown > 0, 'a keyframe click showed no image');
    await settled();
    const after = await view();
    check(after.selected === k, `the strip's keyframe ${k} click selected ${after.selected} in the map`);
    if (after.keyframe) {
      const d0 = dist(before.position, after.keyframe), d1 = dist(after.position, after.keyframe);
      check(d1 < d0, `the view did not come nearer the picked keyframe: ${d0.toFixed(2)} -> ${d1.toFixed(2)} m`);
      followed(before, after, 'picked keyframe');
      flights += `strip pick ${d0.toFixed(2)} -> ${d1.toFixed(2)} m`;
    }
  }
  // A keyframe's camera clicked in the map: of those whose centre is on the
  // canvas, not under the panels, the farthest from the eye.
  await page.evaluate(() => window.scrollTo(0, 0));  // the strip pick scrolled the map away
  const target = await page.evaluate(() => {
    const v = window.__popslamView, eye = v.view().position;
    const kp = JSON.parse(document.getElementById('popslam-data').textContent).keyframes.p;
    let best = null;
    for (let k = 0; k < kp.length / 3; ++k) {
      const p = v.screenOf(k);
      if (!p || document.elementFromPoint(p[0], p[1]) !== document.getElementById('map')) continue;
      const d = Math.hypot(kp[3 * k] - eye[0], kp[3 * k + 1] - eye[1], kp[3 * k + 2] - eye[2]);
      if (!best || d > best.d) best = { k, p, d };
    }
    return best;
  });
  if (target) {
    const before = await view();
    await page.mouse.click(target.p[0], target.p[1]);
    await settled();
    const after = await view();
    check(after.selected >= 0 && after.selected !== before.selected, `clicking keyframe ${target.k}'s camera selected nothing new`);
    if (after.keyframe && after.selected !== before.selected) {
      followed(before, after, 'clicked keyframe');
      flights += `, map click ${dist(before.position, after.keyframe).toFixed(2)} -> ${dist(after.position, after.keyframe).toFixed(2)} m`;
    }
  } else {
    check(cards === 0, 'no keyframe camera to click in the map');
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
    `plots ${plots.map((p) => p.name + ':' + p.drawn + '/' + p.series).join(' ')}, ${cards} keyframe cards, ${edgeLines} edge lines, follow: ${flights || 'none'}, ` +
    `webgl ${state.viewer && state.viewer.webgl}, notes: ${notes.length ? notes.join(' | ') : 'none'}`);
} finally {
  await browser.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
if (failures.length) {
  for (const f of failures) console.error('FAIL: ' + f);
  process.exit(1);
}
