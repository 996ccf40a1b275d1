// The 3D map: plane landmarks as coloured polygons, object tops, the dense
// cloud, keyframe frustums, the trajectory and the ground truth, in the
// run's world frame (z up, floor z = 0). Orbit / pan / zoom with three's
// OrbitControls; a checkbox per layer; a click near a keyframe selects it.
// A selected keyframe (a click here or in the strip) is highlighted and,
// with "follow selection" on, the view flies to it: from behind and above
// the keyframe, looking where it looked (as a SLAM viewer follows its camera).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

function decodeBase64(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
  return out;
}

// A planar 3D polygon as triangles: projected on its own plane, triangulated
// there (handles non-convex outlines), then lifted back.
function polygonGeometry(poly) {
  const pts = poly.map((p) => new THREE.Vector3(p[0], p[1], p[2]));
  const n = new THREE.Vector3();
  for (let i = 0; i < pts.length; ++i) {  // Newell's normal: robust to collinear corners
    const a = pts[i], b = pts[(i + 1) % pts.length];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  if (n.lengthSq() === 0) return null;
  n.normalize();
  const u = new THREE.Vector3().crossVectors(Math.abs(n.z) < 0.9 ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(1, 0, 0), n).normalize();
  const v = new THREE.Vector3().crossVectors(n, u);
  const flat = pts.map((p) => new THREE.Vector2(p.dot(u), p.dot(v)));
  const tris = THREE.ShapeUtils.triangulateShape(flat, []);
  if (tris.length === 0) return null;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pts.flatMap((p) => [p.x, p.y, p.z]), 3));
  g.setIndex(tris.flat());
  return g;
}

function lineOf(flat, color) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(flat, 3));
  return new THREE.Line(g, new THREE.LineBasicMaterial({ color }));
}

export function createViewer(canvas, layerBox, data) {
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f0);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1000);
  camera.up.set(0, 0, 1);  // the run's world is z up
  const layers = {};
  const addLayer = (name, obj, on = true) => {
    obj.visible = on;
    layers[name] = obj;
    scene.add(obj);
  };
  const colors = data.label_colors;

  // Planes and object tops, and their outlines (a wall seen edge-on from
  // above still shows as a line).
  const planes = new THREE.Group();
  const outlines = [];
  for (const p of data.planes) {
    const g = polygonGeometry(p.polygon);
    if (!g) continue;
    const color = colors[p.label] || colors.none;
    const m = new THREE.MeshBasicMaterial({ color, side: THREE.DoubleSide, transparent: true, opacity: 0.55, depthWrite: false });
    const mesh = new THREE.Mesh(g, m);
    mesh.userData = { plane: p.id };
    planes.add(mesh);
    for (let i = 0; i < p.polygon.length; ++i) outlines.push(...p.polygon[i], ...p.polygon[(i + 1) % p.polygon.length]);
  }
  if (outlines.length) {
    const og = new THREE.BufferGeometry();
    og.setAttribute('position', new THREE.Float32BufferAttribute(outlines, 3));
    planes.add(new THREE.LineSegments(og, new THREE.LineBasicMaterial({ color: 0x333333, transparent: true, opacity: 0.6 })));
  }
  addLayer('planes', planes);
  const tops = new THREE.Group();
  for (const t of data.object_tops) {
    const g = polygonGeometry(t.polygon);
    if (g) tops.add(new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: colors.object_top, side: THREE.DoubleSide, transparent: true, opacity: 0.8 })));
  }
  addLayer('object tops', tops);

  // The dense cloud: float32 xyz and uint8 rgb, little-endian, base64.
  if (data.cloud && data.cloud.count > 0) {
    const pos = new Float32Array(decodeBase64(data.cloud.positions).buffer);
    const rgb = decodeBase64(data.cloud.colors);
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(rgb, 3, true));
    addLayer('cloud', new THREE.Points(g, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true })));
  }

  // Keyframe frustums (camera x right, y down, z forward), in one geometry.
  const kf = data.keyframes;
  const nk = kf.t.length;
  const box = new THREE.Box3();
  for (let i = 0; i < nk; ++i) box.expandByPoint(new THREE.Vector3(kf.p[3 * i], kf.p[3 * i + 1], kf.p[3 * i + 2]));
  for (const p of data.planes) for (const X of p.polygon) box.expandByPoint(new THREE.Vector3(...X));
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  const s = Math.min(0.25, 0.03 * size);  // frustum depth [m]: visible, yet small beside the map
  const w = s * 0.5 * data.image_aspect, h = s * 0.5;
  const corners = [[-w, -h, s], [w, -h, s], [w, h, s], [-w, h, s]];
  const segs = [];
  const pose = new THREE.Matrix4();
  const q = new THREE.Quaternion();
  const centres = [];
  for (let i = 0; i < nk; ++i) {
    q.set(kf.q[4 * i], kf.q[4 * i + 1], kf.q[4 * i + 2], kf.q[4 * i + 3]);
    pose.compose(new THREE.Vector3(kf.p[3 * i], kf.p[3 * i + 1], kf.p[3 * i + 2]), q, new THREE.Vector3(1, 1, 1));
    const c = new THREE.Vector3(0, 0, 0).applyMatrix4(pose);
    const cs = corners.map((x) => new THREE.Vector3(...x).applyMatrix4(pose));
    centres.push(c.x, c.y, c.z);
    for (let j = 0; j < 4; ++j) segs.push(c.x, c.y, c.z, cs[j].x, cs[j].y, cs[j].z, cs[j].x, cs[j].y, cs[j].z, cs[(j + 1) % 4].x, cs[(j + 1) % 4].y, cs[(j + 1) % 4].z);
  }
  const cams = new THREE.Group();
  if (nk) {
    const fg = new THREE.BufferGeometry();
    fg.setAttribute('position', new THREE.Float32BufferAttribute(segs, 3));
    cams.add(new THREE.LineSegments(fg, new THREE.LineBasicMaterial({ color: 0x1f4fbf })));
  }
  const pg = new THREE.BufferGeometry();
  pg.setAttribute('position', new THREE.Float32BufferAttribute(centres, 3));
  const picks = new THREE.Points(pg, new THREE.PointsMaterial({ size: 5, sizeAttenuation: false, color: 0x1f4fbf }));
  cams.add(picks);
  addLayer('cameras', cams);
  addLayer('trajectory', lineOf(data.trajectory.p, 0x1f4fbf));
  if (data.gt) addLayer('ground truth', lineOf(data.gt.p, 0xd62728));
  const grid = new THREE.GridHelper(Math.max(2, Math.ceil(size)) * 2, Math.max(2, Math.ceil(size)) * 2, 0xbbbbbb, 0xdddddd);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the floor is x-y
  grid.position.set(Math.round(box.getCenter(new THREE.Vector3()).x), Math.round(box.getCenter(new THREE.Vector3()).y), 0);
  addLayer('floor grid', grid);
  const marker = new THREE.Mesh(new THREE.SphereGeometry(s * 0.15, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff7f0e }));
  marker.visible = false;
  scene.add(marker);
  // The selected keyframe's frustum (its 8 segments, 48 floats of segs),
  // drawn again in the highlight colour.
  const hlGeom = new THREE.BufferGeometry();
  hlGeom.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(48), 3));
  const highlight = new THREE.LineSegments(hlGeom, new THREE.LineBasicMaterial({ color: 0xff7f0e, depthTest: false }));
  highlight.renderOrder = 1;  // over the planes that may hide it
  highlight.visible = false;
  scene.add(highlight);

  // Oblique view from behind the start, the whole map in sight.
  const centre = box.getCenter(new THREE.Vector3());
  // (size is the box's diagonal: about 0.95 of it away, 40 deg down.)
  camera.position.set(centre.x - 0.4 * size, centre.y - 0.65 * size, centre.z + 0.6 * size);
  camera.near = size / 1000;
  camera.far = size * 100;
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  // Follow: the view moves to a selected keyframe (a checkbox, on).
  const followBox = document.createElement('label');
  const followCb = document.createElement('input');
  followCb.type = 'checkbox';
  followCb.checked = true;
  followCb.id = 'follow-selection';
  followBox.append(followCb, ' follow selection');
  for (const name of Object.keys(layers)) {
    const label = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = layers[name].visible;
    cb.dataset.layer = name;
    cb.addEventListener('change', () => { layers[name].visible = cb.checked; render(); });
    label.append(cb, ' ' + name);
    layerBox.append(label);
  }
  layerBox.append(followBox);

  let renderQueued = false;
  function render() {
    if (renderQueued) return;
    renderQueued = true;
    requestAnimationFrame(() => { renderQueued = false; renderer.render(scene, camera); });
  }
  function resize() {
    const r = canvas.parentElement.getBoundingClientRect();
    renderer.setSize(r.width, r.height, false);
    camera.aspect = r.width / Math.max(1, r.height);
    camera.updateProjectionMatrix();
    render();
  }
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  resize();

  // Picking: the keyframe centre nearest the click, within a few pixels.
  const listeners = [];
  const panel = document.getElementById('keyframe-panel');
  // The flight to a keyframe: the eye behind and above it along its
  // horizontal viewing direction, the target ahead of it, both eased over
  // flightMs; the user's orbit takes over from there.
  const flightMs = 600;
  const followDist = Math.max(0.8, Math.min(4, 0.12 * size));
  let flight = null;
  let selected = -1;
  function keyframeView(k) {
    const c = new THREE.Vector3(kf.p[3 * k], kf.p[3 * k + 1], kf.p[3 * k + 2]);
    q.set(kf.q[4 * k], kf.q[4 * k + 1], kf.q[4 * k + 2], kf.q[4 * k + 3]);
    const fwd = new THREE.Vector3(0, 0, 1).applyQuaternion(q);
    const flat = new THREE.Vector3(fwd.x, fwd.y, 0);
    if (flat.lengthSq() < 1e-6) flat.set(1, 0, 0);  // looking straight down or up
    flat.normalize();
    const eye = c.clone().addScaledVector(flat, -followDist).add(new THREE.Vector3(0, 0, 0.6 * followDist));
    const target = c.clone().addScaledVector(fwd, followDist);
    return { eye, target };
  }
  function fly(k) {
    const to = keyframeView(k);
    flight = { t0: performance.now(), eye0: camera.position.clone(), target0: controls.target.clone(), ...to };
    requestAnimationFrame(step);
  }
  function step(now) {
    if (!flight) return;
    const a = Math.min(1, (now - flight.t0) / flightMs);
    const e = a * a * (3 - 2 * a);  // smoothstep
    camera.position.lerpVectors(flight.eye0, flight.eye, e);
    controls.target.lerpVectors(flight.target0, flight.target, e);
    controls.update();
    renderer.render(scene, camera);
    if (a < 1) requestAnimationFrame(step);
    else flight = null;
  }
  controls.addEventListener('start', () => { flight = null; });  // the user's drag wins

  function select(k, notify = false) {
    if (k < 0 || k >= nk) return;
    selected = k;
    marker.position.set(kf.p[3 * k], kf.p[3 * k + 1], kf.p[3 * k + 2]);
    marker.visible = true;
    hlGeom.attributes.position.array.set(segs.slice(48 * k, 48 * k + 48));
    hlGeom.attributes.position.needsUpdate = true;
    hlGeom.computeBoundingSphere();
    highlight.visible = true;
    if (followCb.checked) fly(k);
    panel.hidden = false;
    document.getElementById('keyframe-caption').textContent = 'keyframe ' + k + (kf.stem[k] ? ' (' + kf.stem[k] + ')' : '') + ', t = ' + kf.t[k].toFixed(3) + ' s';
    const imgs = document.getElementById('keyframe-images');
    imgs.replaceChildren();
    const th = data.thumbs[String(k)] || data.thumbs[String(nearestThumb(k))];
    if (th) for (const kind of ['rgb', 'labels', 'depth']) if (th[kind]) {
      const im = document.createElement('img');
      im.src = 'data:image/jpeg;base64,' + th[kind];
      im.title = kind;
      imgs.append(im);
    }
    if (!th) imgs.textContent = 'no image of this keyframe in the report';
    render();
    if (notify) listeners.forEach((f) => f(k));
  }
  const thumbKeys = Object.keys(data.thumbs).map(Number).sort((a, b) => a - b);
  function nearestThumb(k) {
    let best = -1;
    for (const t of thumbKeys) if (best < 0 || Math.abs(t - k) < Math.abs(best - k)) best = t;
    return best;
  }
  const ray = new THREE.Raycaster();
  let down = null;
  canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  canvas.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag, not a click
    const r = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
    ray.setFromCamera(ndc, camera);
    ray.params.Points.threshold = s * 0.5;
    const hit = ray.intersectObject(picks)[0];
    if (hit && cams.visible) select(hit.index, true);
  });

  const ready = new Promise((res) => requestAnimationFrame(() => { renderer.render(scene, camera); res(); }));
  return {
    ready,
    select: (k) => select(k, false),
    onSelect: (f) => listeners.push(f),
    // The view now: eye, orbit target, a flight under way, the selection.
    // eyeOffset: the eye-to-keyframe distance a flight ends at.
    view: () => ({ position: camera.position.toArray(), target: controls.target.toArray(), moving: flight !== null,
                   eyeOffset: Math.hypot(1, 0.6) * followDist, selected, keyframe: selected >= 0 ? [kf.p[3 * selected], kf.p[3 * selected + 1], kf.p[3 * selected + 2]] : null }),
    // Keyframe k's camera centre in client pixels (null outside the view).
    screenOf: (k) => {
      const v = new THREE.Vector3(kf.p[3 * k], kf.p[3 * k + 1], kf.p[3 * k + 2]).project(camera);
      if (!(Math.abs(v.x) < 1 && Math.abs(v.y) < 1 && Math.abs(v.z) < 1)) return null;
      const r = canvas.getBoundingClientRect();
      return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
    },
    summary: () => ({
      layers: Object.keys(layers),
      planes: planes.children.length,
      cloud: data.cloud ? data.cloud.count : 0,
      keyframes: nk,
      webgl: renderer.getContext().getParameter(renderer.getContext().VERSION),
    }),
  };
}
