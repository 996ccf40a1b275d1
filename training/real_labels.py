"""Pseudo-labels for real RGB-D frames: the teacher's classes, kept where the
depth agrees with them.

The teacher (../shared/models/ade20k_deeplabv3_mnv2, ADE20K) is run through
OpenCV dnn; its 32 classes are pooled into other / floor / wall / ceiling.
Where depth exists, a floor plane is fitted (RANSAC) to the teacher's floor
pixels and each pixel's label is checked against the geometry:
  - floor must lie on the floor plane (else ignored: a box top, a reflection);
  - wall must stand on a near-vertical surface (normal within 30 deg of
    horizontal) and ceiling must be well above the camera's floor;
  - a non-floor label on the floor plane is ignored unless the teacher is sure
    (the foot of a wall lies within a few cm of the floor plane).
Pixels the teacher is unsure of (top class probability < 0.6) are ignored.
Output: classes_<stem>.png (0 other, 1 floor, 2 wall, 3 ceiling, 255 ignore)
and rgb_<stem>.png beside it, the layout train.py reads.
"""
import argparse
import os
import sys

import cv2
import numpy as np

IGNORE = 255
TEACHER_FLOOR = (4, 29)
TEACHER_WALL = (1, 15, 23, 19, 9)  # wall, door, painting, curtain, window: all lie in walls
TEACHER_CEILING = (6,)


def teacher_probabilities(net, bgr, size=(320, 240)):
    blob = cv2.dnn.blobFromImage(bgr, 1 / 127.5, size, (127.5, 127.5, 127.5), swapRB=True)
    net.setInput(blob)
    logits = net.forward()[0]  # 32 x h x w
    logits = logits - logits.max(axis=0, keepdims=True)
    e = np.exp(logits)
    p = e / e.sum(axis=0, keepdims=True)
    pooled = np.zeros((4,) + p.shape[1:], np.float32)
    pooled[1] = p[list(TEACHER_FLOOR)].sum(axis=0)
    pooled[2] = p[list(TEACHER_WALL)].sum(axis=0)
    pooled[3] = p[list(TEACHER_CEILING)].sum(axis=0)
    pooled[0] = 1 - pooled[1:].sum(axis=0)
    h, w = bgr.shape[:2]
    return np.stack([cv2.resize(c, (w, h), interpolation=cv2.INTER_LINEAR) for c in pooled])


def back_project(depth_m, f, cx, cy):
    h, w = depth_m.shape
    u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    z = depth_m
    return np.stack([(u - cx) / f * z, (v - cy) / f * z, z], axis=-1)


def fit_plane_ransac(pts, rng, iters=300, tol=0.03):
    """Plane (n, d) with n.X + d = 0 of most inliers; None for < 100 points."""
    if len(pts) < 100:
        return None
    best, best_count = None, 0
    for _ in range(iters):
        s = pts[rng.choice(len(pts), 3, replace=False)]
        n = np.cross(s[1] - s[0], s[2] - s[0])
        norm = np.linalg.norm(n)
        if norm < 1e-9:
            continue
        n /= norm
        d = -n.dot(s[0])
        count = int((np.abs(pts @ n + d) < tol).sum())
        if count > best_count:
            best, best_count = (n, d), count
    n, d = best
    inl = pts[np.abs(pts @ n + d) < tol]
    c = inl.mean(axis=0)
    _, _, vt = np.linalg.svd(inl - c, full_matrices=False)
    n = vt[2]
    d = -n.dot(c)
    if d < 0:  # camera on the positive side
        n, d = -n, -d
    return n, d


def normals(P, valid, k=5):
    """Unit normals from smoothed image-space derivatives of the points."""
    Ps = np.stack([cv2.blur(P[..., i] * valid, (k, k)) for i in range(3)], -1)
    wsum = cv2.blur(valid.astype(np.float32), (k, k))[..., None]
    Ps = Ps / np.maximum(wsum, 1e-6)
    du = np.zeros_like(Ps)
    dv = np.zeros_like(Ps)
    du[:, 1:-1] = Ps[:, 2:] - Ps[:, :-2]
    dv[1:-1] = Ps[2:] - Ps[:-2]
    n = np.cross(du, dv)
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-9)


def label_frame(net, bgr, depth_raw, f, rng, depth_scale=1000.0):
    prob = teacher_probabilities(net, bgr)
    cls = prob.argmax(axis=0).astype(np.uint8)
    conf = prob.max(axis=0)
    out = cls.copy()
    out[conf < 0.6] = IGNORE
    stats = {"floor_plane": False}
    if depth_raw is None:
        return out, stats
    h, w = depth_raw.shape
    z = depth_raw.astype(np.float32) / depth_scale
    valid = (z > 0.3) & (z < 8.0)
    P = back_project(z, f, (w - 1) / 2, (h - 1) / 2)
    floor_px = valid & (cls == 1) & (prob[1] > 0.8)
    pts = P[floor_px]
    if len(pts) > 20000:
        pts = pts[rng.choice(len(pts), 20000, replace=False)]
    plane = fit_plane_ransac(pts, rng)
    if plane is None:
        return out, stats
    n, d = plane
    # Depth noise of a structured-light sensor grows with z^2 (Kinect axial
    # model, Nguyen et al. 2012), with a floor of 3 cm for the plane fit and
    # the unverified focal length.
    tol = np.maximum(0.03, 3 * (0.0012 + 0.0019 * (z - 0.4) ** 2))
    dist = P @ n + d  # height above the floor for the camera-side normal
    on_floor = valid & (np.abs(dist) < tol)
    support = on_floor[floor_px].mean() if floor_px.any() else 0
    if support < 0.6:  # the teacher's floor is not one plane: no geometric check
        return out, stats
    stats["floor_plane"] = True
    stats["camera_height"] = float(d)
    nrm = normals(P, valid.astype(np.float32))
    vertical_surface = np.abs(nrm @ n) < np.sin(np.radians(30))
    out[valid & (cls == 1) & ~on_floor] = IGNORE
    out[valid & (cls != 1) & on_floor & (conf < 0.9)] = IGNORE
    out[valid & (cls == 2) & ~vertical_surface] = IGNORE
    out[valid & (cls == 3) & (dist < 1.5)] = IGNORE
    # Teacher floor without depth (glossy floors give holes): only when sure.
    out[~valid & (cls == 1) & (prob[1] < 0.9)] = IGNORE
    return out, stats


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rgb", required=True, help="folder of colour images")
    ap.add_argument("--depth", help="folder of 16-bit depth PNGs with the same names (optional)")
    ap.add_argument("--depth-scale", type=float, default=1000.0, help="depth units per metre")
    ap.add_argument("--focal", type=float, default=555.0, help="focal length [px] of the depth back-projection")
    ap.add_argument("--teacher", required=True, help="teacher ONNX (320x240 input)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    net = cv2.dnn.readNetFromONNX(a.teacher)
    rng = np.random.default_rng(a.seed)
    names = sorted(x for x in os.listdir(a.rgb) if x.lower().endswith((".png", ".jpg")))
    if not names:
        sys.exit(f"error: {a.rgb}: no images")
    kept = 0
    for i, name in enumerate(names):
        bgr = cv2.imread(os.path.join(a.rgb, name), cv2.IMREAD_COLOR)
        if bgr is None:
            sys.exit(f"error: {os.path.join(a.rgb, name)}: does not decode")
        depth = None
        if a.depth:
            depth = cv2.imread(os.path.join(a.depth, os.path.splitext(name)[0] + ".png"), cv2.IMREAD_UNCHANGED)
        labels, stats = label_frame(net, bgr, depth, a.focal, rng, a.depth_scale)
        stem = os.path.splitext(name)[0]
        cv2.imwrite(os.path.join(a.out, f"rgb_{stem}.png"), bgr)
        cv2.imwrite(os.path.join(a.out, f"classes_{stem}.png"), labels)
        kept += stats["floor_plane"]
        if (i + 1) % 25 == 0 or i + 1 == len(names):
            print(f"real labels: {i + 1}/{len(names)} frames, {kept} with a floor plane", file=sys.stderr)


if __name__ == "__main__":
    main()
