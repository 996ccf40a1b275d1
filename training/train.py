"""Trains the floor / wall / ceiling network and exports it to ONNX.

Data: folders of rgb_<id>.png + classes_<id>.png pairs (0 other, 1 floor,
2 wall, 3 ceiling, 255 ignore): the renderer's exact labels
(`popslam synth-segment`) and pseudo-labels of real frames (real_labels.py).
Never the evaluation sets (TUM fr3 cabinet, ICL office kt3, the corridor
samples): models/README.md.

CPU only; seeded (numpy, torch, the sample order). The final weights are
exported: no checkpoint is picked by a score.
"""
import argparse
import math
import os
import sys
import time

import cv2
import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from export import check_opencv_matches, export_onnx  # noqa: E402
from segnet import CLASSES, INPUT_H, INPUT_W, SegNetFWC, parameter_count  # noqa: E402

IGNORE = 255
STORE_W, STORE_H = 320, 240  # crops are taken from this size, then resized to the input


def load_folder(path, limit=0):
    names = sorted(n for n in os.listdir(path) if n.startswith("classes_") and n.endswith(".png"))
    if limit:
        names = names[:limit]
    if not names:
        sys.exit(f"error: {path}: no classes_<id>.png files")
    images, labels = [], []
    for n in names:
        stem = n[len("classes_"):-len(".png")]
        rgb_path = next((os.path.join(path, f"rgb_{stem}{e}") for e in (".png", ".jpg")
                         if os.path.exists(os.path.join(path, f"rgb_{stem}{e}"))), None)
        if rgb_path is None:
            sys.exit(f"error: {os.path.join(path, n)}: no rgb_{stem}.png beside it")
        bgr = cv2.imread(rgb_path, cv2.IMREAD_COLOR)
        lab = cv2.imread(os.path.join(path, n), cv2.IMREAD_UNCHANGED)
        if bgr is None or lab is None or lab.ndim != 2 or lab.shape != bgr.shape[:2]:
            sys.exit(f"error: {rgb_path}: image or its classes file does not decode or sizes differ")
        bad = (lab > 3) & (lab != IGNORE)
        if bad.any():
            sys.exit(f"error: {os.path.join(path, n)}: class values must be 0-3 or 255")
        images.append(cv2.resize(bgr, (STORE_W, STORE_H), interpolation=cv2.INTER_AREA))
        labels.append(cv2.resize(lab, (STORE_W, STORE_H), interpolation=cv2.INTER_NEAREST))
    return np.stack(images), np.stack(labels)


def augment(bgr, lab, rng):
    """Random crop and scale, mirror, colour, blur, noise: the spread of
    cameras, exposures and surfaces the renderer and one corridor lack."""
    h, w = lab.shape
    s = math.sqrt(rng.uniform(0.45, 1.0))
    aspect = rng.uniform(0.9, 1.1)
    cw = min(w, int(w * s * aspect))
    ch = min(h, int(h * s / aspect))
    x0 = int(rng.integers(0, w - cw + 1))
    y0 = int(rng.integers(0, h - ch + 1))
    img = cv2.resize(bgr[y0:y0 + ch, x0:x0 + cw], (INPUT_W, INPUT_H), interpolation=cv2.INTER_AREA)
    lab = cv2.resize(lab[y0:y0 + ch, x0:x0 + cw], (INPUT_W, INPUT_H), interpolation=cv2.INTER_NEAREST)
    if rng.random() < 0.5:
        img, lab = img[:, ::-1], lab[:, ::-1]
    hsv = cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_BGR2HSV).astype(np.float32)
    hsv[..., 0] = (hsv[..., 0] + rng.uniform(-12, 12)) % 180
    hsv[..., 1] *= rng.uniform(0.5, 1.5)
    img = cv2.cvtColor(np.clip(hsv, 0, 255).astype(np.uint8), cv2.COLOR_HSV2BGR).astype(np.float32)
    img = (img - 128) * rng.uniform(0.6, 1.4) + 128 * rng.uniform(0.6, 1.4)  # contrast, brightness
    img = 255 * (np.clip(img, 0, 255) / 255) ** rng.uniform(0.7, 1.4)  # gamma
    if rng.random() < 0.1:
        g = img.mean(axis=2, keepdims=True)
        img = np.repeat(g, 3, axis=2)
    if rng.random() < 0.25:
        img = cv2.GaussianBlur(img, (0, 0), rng.uniform(0.4, 1.2))
    img = img + rng.normal(0, rng.uniform(0, 5), img.shape)
    img = np.clip(img, 0, 255)
    # Network input: RGB, (x - 127.5) / 127.5 (the runtime's blob).
    x = (img[..., ::-1] - 127.5) / 127.5
    return np.ascontiguousarray(x.transpose(2, 0, 1), dtype=np.float32), np.ascontiguousarray(lab, dtype=np.int64)


def batch(sets, weights, size, rng):
    xs, ys = [], []
    for _ in range(size):
        k = int(rng.choice(len(sets), p=weights))
        imgs, labs = sets[k]
        i = int(rng.integers(len(imgs)))
        x, y = augment(imgs[i], labs[i], rng)
        xs.append(x)
        ys.append(y)
    return torch.from_numpy(np.stack(xs)), torch.from_numpy(np.stack(ys))


def confusion(model, sets, rng, n=64):
    """Per-class IoU on n augmented samples of each set (a progress figure on
    training data, never used to pick a model)."""
    model.eval()
    ious = []
    with torch.no_grad():
        for imgs, labs in sets:
            x, y = batch([(imgs, labs)], [1.0], n, rng)
            p = model(x).argmax(1)
            iou = []
            for c in range(len(CLASSES)):
                inter = ((p == c) & (y == c)).sum().item()
                union = (((p == c) | (y == c)) & (y != IGNORE)).sum().item()
                iou.append(inter / union if union else float("nan"))
            ious.append(iou)
    model.train()
    return ious


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", action="append", required=True,
                    help="folder of rgb_/classes_ pairs, optionally ':weight' (sampling share); repeatable")
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--iterations", type=int, default=4000)
    ap.add_argument("--batch", type=int, default=24)
    ap.add_argument("--lr", type=float, default=4e-3)
    ap.add_argument("--width", type=float, default=0.5, help="channel width multiplier")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--limit", type=int, default=0, help="read at most this many pairs per folder (smoke runs)")
    ap.add_argument("--save-torch", help="also save the state dict here")
    a = ap.parse_args()
    t_start = time.time()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    cv2.setNumThreads(1)
    rng = np.random.default_rng(a.seed)

    sets, weights = [], []
    for spec in a.data:
        path, _, w = spec.partition(":")
        sets.append(load_folder(path, a.limit))
        weights.append(float(w) if w else 1.0)
        print(f"data {path}: {len(sets[-1][0])} pairs, share {weights[-1]}", file=sys.stderr)
    weights = np.array(weights) / sum(weights)

    model = SegNetFWC(a.width)
    print(f"model: {parameter_count(model)} parameters, input {INPUT_W}x{INPUT_H}", file=sys.stderr)
    opt = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=1e-4)
    warm = max(1, a.iterations // 20)

    def lr_at(it):  # linear warm-up, then cosine to 2 % of the peak
        if it < warm:
            return a.lr * (it + 1) / warm
        t = (it - warm) / max(1, a.iterations - warm)
        return a.lr * (0.02 + 0.98 * 0.5 * (1 + math.cos(math.pi * t)))

    model.train()
    running = None
    for it in range(a.iterations):
        for g in opt.param_groups:
            g["lr"] = lr_at(it)
        x, y = batch(sets, weights, a.batch, rng)
        loss = F.cross_entropy(model(x), y, ignore_index=IGNORE)
        opt.zero_grad()
        loss.backward()
        opt.step()
        running = loss.item() if running is None else 0.98 * running + 0.02 * loss.item()
        if (it + 1) % 100 == 0 or it + 1 == a.iterations:
            print(f"iteration {it + 1}/{a.iterations} loss {running:.4f} lr {lr_at(it):.5f} "
                  f"{time.time() - t_start:.0f} s", file=sys.stderr, flush=True)
    for (path, _, _), iou in zip((s.partition(":") for s in a.data), confusion(model, sets, rng)):
        print(f"train-set IoU {path}: " + " ".join(f"{c} {v:.3f}" for c, v in zip(CLASSES, iou)), file=sys.stderr)

    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    if a.save_torch:
        torch.save(model.state_dict(), a.save_torch)
    export_onnx(model, a.out, INPUT_W, INPUT_H)
    diff = check_opencv_matches(model, a.out, INPUT_W, INPUT_H)
    print(f"exported {a.out}: OpenCV dnn vs torch max |diff| {diff:.2e}", file=sys.stderr)
    if not diff < 1e-3:
        sys.exit(f"error: {a.out}: OpenCV dnn output differs from torch by {diff}")
    print(f"wall time {time.time() - t_start:.0f} s on {a.threads} threads", file=sys.stderr)


if __name__ == "__main__":
    main()
