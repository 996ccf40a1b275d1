#!/usr/bin/env bash
# The direct odometry's ablation (issue 30): one sequence run as
#   features   the feature odometry, every 10th frame a keyframe (the default)
#   plain      direct odometry without pop-up depth (constant start, no scale)
#   direct     Depth-Enhanced direct odometry (pop-up depth fused), LSD Pop-up SLAM
#   hybrid     direct, with the feature odometry where the tracking is lost
# each from the ground-truth start, scored by ATE without alignment and with
# se3 / sim3 (the scale tells a scale drift) against the sequence's GT.
#
# usage: scripts/ablation_direct.sh DATASET CAMERA OUT [extra `popslam run` arguments]
#   e.g. scripts/ablation_direct.sh /tmp/room build/room/calib.yaml /tmp/abl --masks /tmp/room/masks
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${POPSLAM:-$here/build/apps/popslam}
[ $# -ge 3 ] || { echo "usage: $0 DATASET CAMERA OUT [run arguments]" >&2; exit 2; }
dataset=$1 camera=$2 out=$3
shift 3
mkdir -p "$out"
printf 'odometry:\n  source: direct\n  direct:\n    tracking:\n      popup_depth: false\n' > "$out/plain.yaml"
printf 'odometry:\n  source: direct\n' > "$out/direct.yaml"
printf 'odometry:\n  source: hybrid\n' > "$out/hybrid.yaml"
printf '{}\n' > "$out/features.yaml"

ate() {  # ate GT EST ALIGN -> "rmse scale"
  "$bin" eval ate --gt "$1" --est "$2" --align "$3" 2>/dev/null | awk '/^rmse/ {r=$2} /^scale/ {s=$2} END {print r, s}'
}

printf '%-9s %9s %9s %9s %7s %6s %9s %8s\n' run "ate_m" "se3_m" "sim3_m" scale kfs "path_m" "frames/s"
for mode in features plain direct hybrid; do
  run_out="$out/$mode"
  log="$out/$mode.log"
  if ! "$bin" run --dataset "$dataset" --camera "$camera" --init-from-gt --config "$out/$mode.yaml" \
      --no-progress --out "$run_out" "$@" > "$log" 2>&1; then
    echo "$mode: failed (see $log)"
    continue
  fi
  gt="$run_out/groundtruth_frames.txt"
  [ -f "$gt" ] || gt="$run_out/groundtruth_keyframes.txt"
  read -r a _ < <(ate "$gt" "$run_out/trajectory.txt" none)
  read -r b _ < <(ate "$gt" "$run_out/trajectory.txt" se3)
  read -r c s < <(ate "$gt" "$run_out/trajectory.txt" sim3)
  length=$("$bin" eval ate --gt "$gt" --est "$run_out/trajectory.txt" --align none 2>/dev/null | awk '/^gt_length/ {print $2}')
  kfs=$(wc -l < "$run_out/keyframes.txt")
  fps=$(grep -o '[0-9.]* frames/s' "$log" | tail -1 | cut -d' ' -f1)
  printf '%-9s %9.4f %9.4f %9.4f %7.3f %6d %9.2f %8s\n' "$mode" "$a" "$b" "$c" "$s" "$kfs" "$length" "$fps"
done
