#!/usr/bin/env bash
# Reproduces the shipped models/segnet_fwc.onnx from nothing but the project,
# Debian's python3-torch / python3-opencv / python3-onnx and
# ../shared/data/icsl_corridor_train (real frames, training only) with the
# teacher ../shared/models/ade20k_deeplabv3_mnv2 (models/README.md).
#   training/reproduce.sh [WORK_DIR] [OUT_ONNX]
# Prints the wall time of each step and in all. CPU only (2 threads).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK="${1:-build/training}"
OUT="${2:-models/segnet_fwc.onnx}"
SHARED="${POPSLAM_SHARED:-../shared}"
PY=/usr/bin/python3  # Debian's interpreter: python3-torch lives there
BIN=build/apps/popslam
[ -x "$BIN" ] || { echo "error: $BIN not built (run scripts/setup.sh first)" >&2; exit 2; }
for f in "$SHARED/data/icsl_corridor_train/rgb" "$SHARED/models/ade20k_deeplabv3_mnv2/ade20k_deeplabv3_mnv2_320x240.onnx"; do
  [ -e "$f" ] || { echo "error: $f not found (set POPSLAM_SHARED)" >&2; exit 2; }
done
"$PY" -c "import torch, cv2, onnx" 2>/dev/null ||
  { echo "error: $PY lacks torch / cv2 / onnx: apt-get install python3-torch python3-opencv python3-onnx" >&2; exit 2; }
mkdir -p "$WORK"
t0=$(date +%s)

step() { echo "== $1 ($(($(date +%s) - t0)) s)" >&2; }
step "synthetic scenes with exact labels"
rm -rf "$WORK/synth"
"$BIN" synth-segment --out "$WORK/synth" --count 4000 --seed 7
step "teacher pseudo-labels of the real corridor, checked against its depth"
rm -rf "$WORK/icsl"
"$PY" training/real_labels.py --rgb "$SHARED/data/icsl_corridor_train/rgb" \
  --depth "$SHARED/data/icsl_corridor_train/depth" \
  --teacher "$SHARED/models/ade20k_deeplabv3_mnv2/ade20k_deeplabv3_mnv2_320x240.onnx" --out "$WORK/icsl" --seed 1
step "training"
"$PY" training/train.py --data "$WORK/synth:0.7" --data "$WORK/icsl:0.3" --out "$OUT" --seed 1 --threads 2 \
  --iterations 12000 --batch 16 --width 0.5
step "done: $OUT"
