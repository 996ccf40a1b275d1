// The run's plots (uPlot, the global the inlined uPlot.iife.min.js defines):
// the trajectory from above against the ground truth, ATE and RPE over time,
// per-keyframe stage timings (stacked), planes and factors, tracking state.
const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];

function box(parent, title) {
  const d = document.createElement('div');
  d.className = 'plot';
  const h = document.createElement('h3');
  h.textContent = title;
  d.append(h);
  parent.append(d);
  return d;
}

function plotWidth(parent) {
  // Two plots a row on a wide page (room left for a scroll bar that the
  // plots themselves may bring); at least 320 px.
  return Math.max(320, Math.floor(Math.min(parent.clientWidth || 1200, 1400) / 2) - 48);
}

// x and y ranges with one scale in both (metres per pixel), the data
// centred: a trajectory from above keeps its shape.
function equalRanges(xs, ys, w, h) {
  const lo = (a) => Math.min(...a), hi = (a) => Math.max(...a);
  const x0 = lo(xs), x1 = hi(xs), y0 = lo(ys), y1 = hi(ys);
  const m = Math.max((x1 - x0) / w, (y1 - y0) / h, 1e-3 / Math.min(w, h)) * 1.1;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  return { x: [cx - m * w / 2, cx + m * w / 2], y: [cy - m * h / 2, cy + m * h / 2] };
}

export function createPlots(parent, data) {
  const plots = [];
  const W = plotWidth(parent), H = 260;
  const add = (name, title, opts, d) => {
    const u = new uPlot(Object.assign({ width: W, height: H }, opts), d, box(parent, title));
    plots.push({ name, u });
    return u;
  };
  const time = { time: false };
  const secAxis = { label: 't [s]' };

  // Trajectory from above: x-y of every keyframe, mode 2 (x not sorted).
  const kf = data.keyframes;
  const xy = (flat) => [flat.filter((_, i) => i % 3 === 0), flat.filter((_, i) => i % 3 === 1)];
  if (kf.t.length) {
    const series = [{}, { label: 'estimate', stroke: PALETTE[0], width: 2 }];
    const d = [null, xy(data.trajectory.p)];
    if (data.gt) {
      series.push({ label: 'ground truth', stroke: PALETTE[3], width: 2 });
      d.push(xy(data.gt.p));
    }
    const all = d.slice(1);
    // The plotting area: the plot less its axes (about 60 px left, 50 below).
    const r = equalRanges(all.flatMap((s) => s[0]), all.flatMap((s) => s[1]), W - 60, H - 50);
    add('topview', 'Trajectory from above (x, y [m])' + (data.gt ? ', ground truth after ' + data.gt.alignment : ''),
      { mode: 2, scales: { x: { time: false, auto: false, range: r.x }, y: { auto: false, range: r.y } }, series,
        axes: [{ label: 'x [m]' }, { label: 'y [m]' }],
        legend: { live: false } }, d);
  }

  const e = data.eval;
  if (e && e.ate_series) {
    add('ate', 'ATE over time [m]', { scales: { x: time }, series: [{ label: 't' }, { label: 'ATE', stroke: PALETTE[3], width: 1.5 }],
      axes: [secAxis, { label: 'm' }] }, [e.ate_series.t, e.ate_series.e]);
  }
  if (e && e.rpe_series) {
    add('rpe', 'RPE between consecutive keyframes', {
      scales: { x: time, m: {}, deg: {} },
      series: [{ label: 't' }, { label: 'translation [m]', stroke: PALETTE[0], scale: 'm' }, { label: 'rotation [deg]', stroke: PALETTE[1], scale: 'deg' }],
      axes: [secAxis, { label: 'm', scale: 'm' }, { label: 'deg', scale: 'deg', side: 1, grid: { show: false } }],
    }, [e.rpe_series.t, e.rpe_series.trans, e.rpe_series.rot]);
  }

  const pk = data.per_keyframe;
  if (pk && pk.t.length) {
    // Stacked timings: series k draws the sum of stages k..n-1, filled to 0,
    // the largest sum first so each smaller one paints over it; the legend
    // shows each stage's own time.
    const stages = pk.stage_names;
    const raw = stages.map((s) => pk.stage_ms[s]);
    const cum = stages.map((_, k) => pk.t.map((_, i) => raw.slice(k).reduce((a, r) => a + r[i], 0)));
    add('timings', 'Stage timings per keyframe (stacked) [ms]', {
      scales: { x: time, y: { range: (u, lo, hi) => [0, hi > 0 ? hi * 1.05 : 1] } },
      series: [{ label: 't' }, ...stages.map((s, k) => ({
        label: s, stroke: PALETTE[k % PALETTE.length], fill: PALETTE[k % PALETTE.length] + '99', width: 1,
        value: (u, v, si, i) => (i == null ? '--' : raw[k][i].toFixed(1)),
      }))],
      axes: [secAxis, { label: 'ms' }],
    }, [pk.t, ...cum]);
    add('graph', 'Map and graph after each keyframe', {
      scales: { x: time, n: {}, f: {} },
      series: [{ label: 't' }, { label: 'planes', stroke: PALETTE[2], scale: 'n', width: 2 }, { label: 'factors', stroke: PALETTE[4], scale: 'f', width: 2 }],
      axes: [secAxis, { label: 'planes', scale: 'n' }, { label: 'factors', scale: 'f', side: 1, grid: { show: false } }],
    }, [pk.t, pk.planes, pk.factors]);
    // Tracking state: the source of each keyframe's motion, as a step line
    // over the categories (the y axis names them).
    const cats = pk.source_names;
    add('tracking', 'Tracking: where each keyframe\u2019s motion came from', {
      scales: { x: time, y: { range: [-0.5, cats.length - 0.5] } },
      series: [{ label: 't' },
        { label: 'source', stroke: PALETTE[0], width: 2, paths: uPlot.paths.stepped({ align: 1 }), value: (u, v) => (v == null ? '--' : cats[v]) },
        { label: 'planes measured', stroke: PALETTE[2], scale: 'm', width: 1 }],
      axes: [secAxis, { values: (u, ticks) => ticks.map((v) => (Number.isInteger(v) && cats[v]) || ''), splits: () => cats.map((_, i) => i), size: 110 },
        { scale: 'm', side: 1, label: 'planes measured', grid: { show: false } }],
    }, [pk.t, pk.source, pk.planes_measured]);
  }

  return {
    // What the browser test checks: each plot's series drew a path.
    summary: () => plots.map(({ name, u }) => ({
      name,
      series: u.series.length - 1,
      points: u.mode === 2 ? u.data[1][0].length : u.data[0].length,
      drawn: u.series.slice(1).filter((s) => s._paths && s._paths.stroke).length,
    })),
  };
}
