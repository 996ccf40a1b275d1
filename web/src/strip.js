// The strip of keyframes: each keyframe the report has images of, with the
// run's overlays (its selected ground-wall edges over the image, labels over
// the image, depth), each overlay with a checkbox; a click selects the
// keyframe in the 3D map, a keyframe picked in the map scrolls the strip to it.
const SVG = 'http://www.w3.org/2000/svg';

// The edges of one keyframe as an SVG over its image, in the input image's
// pixels (the SVG stretches with the image). A kept wall's edge is red, an
// edge that gave no kept wall grey and dashed; the tooltip names the plane.
function edgeOverlay(e) {
  const svg = document.createElementNS(SVG, 'svg');
  svg.setAttribute('class', 'edges');
  svg.setAttribute('viewBox', `0 0 ${e.size[0]} ${e.size[1]}`);
  svg.setAttribute('preserveAspectRatio', 'none');
  const width = Math.max(1.5, e.size[0] / 160 * 1.5);  // about 1.5 px at the thumbnail's width
  for (const [u0, v0, u1, v1, plane] of e.lines) {
    const l = document.createElementNS(SVG, 'line');
    for (const [k, v] of Object.entries({ x1: u0, y1: v0, x2: u1, y2: v1 })) l.setAttribute(k, v);
    l.setAttribute('stroke', plane >= 0 ? '#ff2020' : '#b0b0b0');
    l.setAttribute('stroke-width', width);
    if (plane < 0) l.setAttribute('stroke-dasharray', `${3 * width} ${2 * width}`);
    l.dataset.plane = plane;
    const t = document.createElementNS(SVG, 'title');
    t.textContent = plane >= 0 ? 'edge of plane ' + plane : 'edge without a kept wall';
    l.append(t);
    svg.append(l);
  }
  return svg;
}

export function createStrip(parent, data, onPick) {
  const items = new Map();
  const keys = Object.keys(data.thumbs).map(Number).sort((a, b) => a - b);
  const edges = data.edges || {};
  if (keys.length === 0) {
    parent.textContent = 'No keyframe images in this report (the run wrote no labels/ or depth/, and no --dataset was given).';
  }
  // One checkbox per overlay: the class on the strip hides it in every card.
  const toggles = document.createElement('div');
  toggles.id = 'strip-overlays';
  for (const [kind, label] of [['edges', 'selected edges'], ['labels', 'labels'], ['depth', 'depth']]) {
    const l = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = true;
    cb.dataset.overlay = kind;
    cb.addEventListener('change', () => parent.classList.toggle('hide-' + kind, !cb.checked));
    l.append(cb, ' ' + label);
    toggles.append(l);
  }
  if (keys.length) parent.before(toggles);
  for (const k of keys) {
    const th = data.thumbs[String(k)];
    const card = document.createElement('figure');
    card.className = 'kf';
    card.dataset.keyframe = k;
    let first = true;
    for (const kind of ['rgb', 'labels', 'depth']) {
      if (!th[kind]) continue;
      const im = document.createElement('img');
      im.loading = 'lazy';
      im.src = 'data:image/jpeg;base64,' + th[kind];
      im.title = kind;
      im.className = kind;
      // The edges go over the first image (the input image, else the labels).
      if (first && edges[String(k)]) {
        const wrap = document.createElement('div');
        wrap.className = 'kf-edges';
        wrap.append(im, edgeOverlay(edges[String(k)]));
        card.append(wrap);
      } else {
        card.append(im);
      }
      first = false;
    }
    const cap = document.createElement('figcaption');
    const e = edges[String(k)];
    cap.textContent = '#' + k + (data.keyframes.stem[k] ? ' ' + data.keyframes.stem[k] : '') + (e ? ', ' + e.lines.length + ' edges' : '');
    card.append(cap);
    card.addEventListener('click', () => { select(k); onPick(k); });
    parent.append(card);
    items.set(k, card);
  }
  function select(k) {
    for (const c of items.values()) c.classList.remove('selected');
    let best = null;
    for (const key of items.keys()) if (best === null || Math.abs(key - k) < Math.abs(best - k)) best = key;
    if (best === null) return;
    const c = items.get(best);
    c.classList.add('selected');
    c.scrollIntoView({ block: 'nearest', inline: 'center' });
  }
  return { select };
}
