#!/usr/bin/env bash
# Reproduces the shipped models/orb_vocabulary.bin (models/README.md): renders
# random indoor scenes with the project's renderer, keeps their colour images,
# and trains on them with the real ICSL corridor frames of
# ../shared/data/icsl_corridor_train (training data only; none of the
# evaluation sets). Seeded: the same build writes the same file to the byte.
#   scripts/train_vocabulary.sh [WORK_DIR] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
WORK="${1:-build/vocabulary}"
OUT="${2:-models/orb_vocabulary.bin}"
SHARED="${POPSLAM_SHARED:-../shared}"
BIN=build/apps/popslam
[ -x "$BIN" ] || { echo "error: $BIN not built (run scripts/setup.sh first)" >&2; exit 2; }
ICSL="$SHARED/data/icsl_corridor_train/rgb"
[ -d "$ICSL" ] || { echo "error: $ICSL not found (set POPSLAM_SHARED)" >&2; exit 2; }
t0=$(date +%s)
rm -rf "$WORK/synth" "$WORK/synth_rgb"
"$BIN" synth-segment --out "$WORK/synth" --count 400 --seed 21 --width 640 --image-height 480
# Only the colour images: the folder also holds label and class PNGs.
mkdir -p "$WORK/synth_rgb"
mv "$WORK/synth"/rgb_*.png "$WORK/synth_rgb/"
echo "== rendered in $(($(date +%s) - t0)) s" >&2
"$BIN" vocabulary --images "$ICSL" --images "$WORK/synth_rgb" --out "$OUT" \
  --k 10 --levels 4 --iterations 8 --max-features 1000 --seed 1
echo "== $OUT: $(stat -c %s "$OUT") bytes, $(($(date +%s) - t0)) s in all" >&2
