// The strip of keyframes: each keyframe the report has images of, with the
// run's overlays (labels over the image, depth); a click selects it in the
// 3D map, a keyframe picked in the map scrolls the strip to it.
export function createStrip(parent, data, onPick) {
  const items = new Map();
  const keys = Object.keys(data.thumbs).map(Number).sort((a, b) => a - b);
  if (keys.length === 0) {
    parent.textContent = 'No keyframe images in this report (the run wrote no labels/ or depth/, and no --dataset was given).';
  }
  for (const k of keys) {
    const th = data.thumbs[String(k)];
    const card = document.createElement('figure');
    card.className = 'kf';
    for (const kind of ['rgb', 'labels', 'depth']) {
      if (!th[kind]) continue;
      const im = document.createElement('img');
      im.loading = 'lazy';
      im.src = 'data:image/jpeg;base64,' + th[kind];
      im.title = kind;
      card.append(im);
    }
    const cap = document.createElement('figcaption');
    cap.textContent = '#' + k + (data.keyframes.stem[k] ? ' ' + data.keyframes.stem[k] : '');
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
