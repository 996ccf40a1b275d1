"""Per-class IoU of an exported model on folders of rgb_/classes_ pairs, run
through OpenCV dnn as the C++ runtime runs it (bilinear logits to the image
size, argmax). For validation data only; the evaluation sets are scored by
`popslam eval-segment`.
"""
import argparse
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from segnet import CLASSES, INPUT_H, INPUT_W  # noqa: E402


def predict(net, bgr):
    blob = cv2.dnn.blobFromImage(bgr, 1 / 127.5, (INPUT_W, INPUT_H), (127.5, 127.5, 127.5), swapRB=True)
    net.setInput(blob)
    out = net.forward()[0]
    h, w = bgr.shape[:2]
    up = np.stack([cv2.resize(c, (w, h), interpolation=cv2.INTER_LINEAR) for c in out])
    return up.argmax(0)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--model", required=True)
    ap.add_argument("folders", nargs="+")
    a = ap.parse_args()
    net = cv2.dnn.readNetFromONNX(a.model)
    for folder in a.folders:
        inter = np.zeros(len(CLASSES))
        union = np.zeros(len(CLASSES))
        names = sorted(n for n in os.listdir(folder) if n.startswith("classes_"))
        for n in names:
            stem = n[len("classes_"):-4]
            bgr = cv2.imread(os.path.join(folder, f"rgb_{stem}.png"))
            lab = cv2.imread(os.path.join(folder, n), cv2.IMREAD_UNCHANGED)
            p = predict(net, bgr)
            valid = lab != 255
            for c in range(len(CLASSES)):
                inter[c] += ((p == c) & (lab == c) & valid).sum()
                union[c] += (((p == c) | (lab == c)) & valid).sum()
        iou = inter / np.maximum(union, 1)
        print(f"{folder}: {len(names)} images, pooled IoU " + " ".join(f"{c} {v:.3f}" for c, v in zip(CLASSES, iou)))


if __name__ == "__main__":
    main()
