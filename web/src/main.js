// The report page: reads the run's data (the JSON popslam report inlined),
// lists what is missing, then builds the 3D map, the plots, the keyframe
// strip and the run's figures. window.__popslamReady is set once all of it
// has been drawn (the browser test waits for it).
import { createViewer } from './viewer.js';
import { createPlots } from './plots.js';
import { createStrip } from './strip.js';

const data = JSON.parse(document.getElementById('popslam-data').textContent);

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function fmt(x) {
  if (typeof x !== 'number') return String(x);
  if (Number.isInteger(x)) return String(x);
  return Math.abs(x) >= 100 ? x.toFixed(1) : x.toPrecision(4);
}

// A table of key / value rows from a flat object (nested objects as JSON).
function table(obj) {
  const t = el('table');
  for (const [k, v] of Object.entries(obj)) {
    const tr = el('tr');
    tr.append(el('th', {}, k), el('td', {}, typeof v === 'object' && v !== null ? JSON.stringify(v) : fmt(v)));
    t.append(tr);
  }
  return t;
}

function showHeader() {
  document.getElementById('title').textContent = 'popslam report: ' + data.title;
  document.title = 'popslam report: ' + data.title;
  const s = data.stats || {};
  const parts = [];
  if (s.frames !== undefined) parts.push(s.frames + ' frames');
  parts.push(data.keyframes.t.length + ' keyframes');
  parts.push(data.planes.length + ' planes');
  if (s.factors !== undefined) parts.push(s.factors + ' factors');
  if (s.loop_closures !== undefined) parts.push(s.loop_closures + ' loop closures');
  if (data.eval && data.eval.ate) parts.push('ATE rmse ' + fmt(data.eval.ate.stats.rmse) + ' m (' + data.eval.ate.align + ')');
  if (data.cloud) parts.push(data.cloud.count + ' of ' + data.cloud.total + ' cloud points shown');
  document.getElementById('summary').textContent = parts.join(' \u00b7 ');
}

function showNotes() {
  const box = document.getElementById('notes');
  for (const n of data.notes) box.append(el('div', { class: 'note' }, n));
  box.hidden = data.notes.length === 0;
}

function showEval() {
  const box = document.getElementById('eval');
  const e = data.eval;
  if (!e || (!e.ate && !e.rpe)) {
    box.append(el('p', {}, 'No ground-truth trajectory: no ATE or RPE (give --gt, or run on a sequence with ground truth).'));
  }
  if (e && e.ate) {
    box.append(el('h3', {}, 'ATE (' + e.ate.align + ' alignment, ' + e.gt_source + ')'));
    box.append(table(e.ate.stats));
  }
  if (e && e.rpe) {
    box.append(el('h3', {}, 'RPE between consecutive keyframes'));
    box.append(table(e.rpe.stats));
  }
  if (e && e.depth) {
    box.append(el('h3', {}, 'Depth of the run\u2019s depth/ against the dataset\u2019s (popslam eval-depth)'));
    box.append(table(e.depth));
  }
  if (e && e.planes) {
    box.append(el('h3', {}, 'Plane normals against RANSAC planes of the GT depth (popslam eval-planes)'));
    box.append(table(e.planes));
  }
  if (data.map_eval_missing) box.append(el('p', { id: 'map-eval-missing' }, data.map_eval_missing + '.'));
}

function showSettings() {
  const box = document.getElementById('settings');
  if (data.stats) {
    const flat = {};
    for (const [k, v] of Object.entries(data.stats)) if (typeof v !== 'object' || v === null) flat[k] = v;
    box.append(el('h3', {}, 'stats.json'), table(flat));
    const nested = el('details');
    nested.append(el('summary', {}, 'stats.json: everything'), el('pre', {}, JSON.stringify(data.stats, null, 1)));
    box.append(nested);
  }
  if (data.config) {
    const d = el('details');
    d.append(el('summary', {}, 'config.yaml: the run configuration'), el('pre', {}, data.config));
    box.append(d);
  }
  box.append(table({ 'report of': data.run_dir, dataset: data.dataset || '(none given)' }));
}

async function start() {
  showHeader();
  showNotes();
  const viewer = createViewer(document.getElementById('map'), document.getElementById('layers'), data);
  const strip = createStrip(document.getElementById('strip'), data, (k) => viewer.select(k));
  viewer.onSelect((k) => strip.select(k));
  const plots = createPlots(document.getElementById('plots'), data);
  showEval();
  showSettings();
  // The map's first frame is drawn in an animation frame; the plots drew
  // when made (uPlot commits in a microtask, done by now).
  await viewer.ready;
  window.__popslamPlots = plots.summary();
  window.__popslamViewer = viewer.summary();
  window.__popslamView = { view: viewer.view, screenOf: viewer.screenOf };  // the browser test's probe of the 3D view
  // Milliseconds from the start of navigation to everything drawn.
  window.__popslamReadyMs = performance.now();
  window.__popslamReady = true;
}

start().catch((e) => {
  window.__popslamError = String(e && e.stack || e);
  console.error('popslam report: ' + window.__popslamError);
});
