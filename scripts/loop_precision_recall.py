#!/usr/bin/env python3
"""Precision and recall of the accepted loops of popslam runs, against the GT.

usage: scripts/loop_precision_recall.py LABEL OUT GT [LABEL OUT GT ...]

OUT is a `popslam run --out` folder (stats.json, trajectory.txt), GT the TUM
ground truth of its frames (OUT/groundtruth_keyframes.txt for the real sets,
the synthetic sequence's groundtruth.txt). Per run, one table row:
- accepted: loop factors (stats.json proximity_loops + appearance_loops.loops,
  each count also split by source);
  true when within 0.3 m and 10 deg of the GT relative pose (the error the run
  logged); precision = true / accepted.
- a loop exists at keyframe j when an older keyframe i is at least 20
  keyframes (loop_closure.min_gap_keyframes) and 2 m of GT path
  (loop_closure.min_path) back, with GT camera centres within 1 m and optical
  axes within 30 deg (the views overlap); recall = keyframes j with a true
  accepted loop / keyframes j where one exists.
- drift: at those pairs, the error of the run's relative pose (trajectory.txt)
  against the GT's, median and max [m]: with loop closure off, how far off the
  prediction at the loop is (proximity loops need it under 1 m).
"""
import json
import math
import sys

MAX_M, MAX_DEG = 0.3, 10.0
GAP, PATH, NEAR_M, NEAR_DEG = 20, 2.0, 1.0, 30.0


def read_tum(path):
    rows = []
    for line in open(path):
        f = line.split()
        if len(f) < 8 or line.startswith('#'):
            continue
        rows.append([float(x) for x in f[:8]])
    return rows


def rot(q):  # qx qy qz qw -> 3x3 rows
    x, y, z, w = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def pose(row):
    return rot(row[4:8]), row[1:4]


def rel_t(a, b):  # translation of T_a^-1 T_b
    Ra, ta = a
    d = [b[1][i] - ta[i] for i in range(3)]
    return [sum(Ra[r][c] * d[r] for r in range(3)) for c in range(3)]


def nearest(gt, t):
    lo, hi = 0, len(gt) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if gt[mid][0] < t:
            lo = mid + 1
        else:
            hi = mid
    best = min((i for i in (lo - 1, lo) if 0 <= i < len(gt)), key=lambda i: abs(gt[i][0] - t))
    return gt[best]


def row(label, out, gt_path):
    stats = json.load(open(out + '/stats.json'))
    prox = list(stats.get('proximity_loops', []))
    app = list(stats['appearance_loops']['loops'])
    loops = prox + app
    est = read_tum(out + '/trajectory.txt')
    gt_all = sorted(read_tum(gt_path))
    gt = [pose(nearest(gt_all, r[0])) for r in est]
    ep = [pose(r) for r in est]
    n = len(gt)
    path = [0.0]
    for k in range(1, n):
        path.append(path[-1] + math.dist(gt[k][1], gt[k - 1][1]))
    exists, drift = set(), []
    for j in range(n):
        for i in range(0, j - GAP + 1):
            if path[j] - path[i] < PATH or math.dist(gt[i][1], gt[j][1]) > NEAR_M:
                continue
            za = [gt[i][0][r][2] for r in range(3)]
            zb = [gt[j][0][r][2] for r in range(3)]
            if sum(a * b for a, b in zip(za, zb)) < math.cos(math.radians(NEAR_DEG)):
                continue
            exists.add(j)
            drift.append(math.dist(rel_t(ep[i], ep[j]), rel_t(gt[i], gt[j])))
    def ok(l):
        return 0 <= l['error_vs_gt_m'] <= MAX_M and l['error_vs_gt_deg'] <= MAX_DEG
    true = [l for l in loops if ok(l)]
    true_app = sum(ok(l) for l in app)
    found = {l['keyframe'] for l in true} & exists
    worst = max(loops, key=lambda l: l['error_vs_gt_m'], default=None)
    drift.sort()
    return (label, f"{len(loops)} ({len(prox)} + {len(app)})", f"{len(true)} ({len(true) - true_app} + {true_app})",
            f"{100 * len(true) / len(loops):.0f} %" if loops else "-",
            len(exists), len(found), f"{100 * len(found) / len(exists):.0f} %" if exists else "-",
            f"{worst['error_vs_gt_m']:.3f} m / {worst['error_vs_gt_deg']:.1f} deg" if worst else "-",
            f"{drift[len(drift) // 2]:.2f} / {drift[-1]:.2f}" if drift else "-")


def main(argv):
    if len(argv) < 3 or len(argv) % 3:
        print(__doc__, file=sys.stderr)
        return 2
    print("| run | accepted (proximity + appearance) | true (the same) | precision | keyframes with a loop | found | recall | worst accepted vs GT | drift at them, median / max [m] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for k in range(0, len(argv), 3):
        print("| " + " | ".join(str(c) for c in row(*argv[k:k + 3])) + " |")
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
