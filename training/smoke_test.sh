#!/usr/bin/env bash
# Smoke test of the training tool: PY POPSLAM_BIN WORK_DIR.
# Renders 8 labelled images, trains 6 iterations twice with one seed (the
# two exports must be identical), exports (train.py fails when OpenCV dnn and
# torch disagree by more than 1e-3), then scores the exported model with the
# C++ learned backend. Exit 77 = skipped (no torch).
set -euo pipefail
PY="$1" BIN="$2" WORK="$3"
HERE="$(cd "$(dirname "$0")" && pwd)"
"$PY" -c "import torch, cv2, onnx" 2>/dev/null || { echo "skipped: $PY lacks torch / cv2 / onnx"; exit 77; }
rm -rf "$WORK" && mkdir -p "$WORK"
"$BIN" synth-segment --out "$WORK/data" --count 8 --seed 3 --width 160 --image-height 120
"$PY" "$HERE/train.py" --data "$WORK/data" --out "$WORK/model.onnx" --iterations 6 --batch 4 --seed 1 --threads 2
# Same seed, same model: the exported weights must be identical to the byte.
"$PY" "$HERE/train.py" --data "$WORK/data" --out "$WORK/again.onnx" --iterations 6 --batch 4 --seed 1 --threads 2
cmp "$WORK/model.onnx" "$WORK/again.onnx" || { echo "error: two seeded trainings gave different models" >&2; exit 1; }
printf 'segment:\n  backend: learned\n  learned:\n    model: %s\n' "$WORK/model.onnx" > "$WORK/learned.yaml"
"$BIN" eval-segment --dataset "$WORK/data" --seg learned --config "$WORK/learned.yaml" --json > "$WORK/score.json"
"$PY" - "$WORK/score.json" <<'PYEOF'
import json, math, sys
s = json.load(open(sys.argv[1]))
assert s["segmenter"] == "learned", s["segmenter"]
assert s["failed"] == 0 and len(s["per_frame"]) == 8, s
assert all(math.isfinite(f["iou"]) and 0 <= f["iou"] <= 1 for f in s["per_frame"]), s
print("training smoke: exported model loads in the C++ runtime; mean floor IoU after 6 iterations",
      round(s["mean_iou"], 3))
PYEOF
