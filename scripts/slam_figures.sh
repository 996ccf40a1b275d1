#!/usr/bin/env bash
# Reproduces the SLAM figures of the issue tracker's closing notes: ATE rmse
# (no alignment, from the first ground-truth pose) as metres and % of the GT
# path, and the map's depth and plane-normal errors against the GT depth.
#
#   scripts/slam_figures.sh [--config FILE] [--work DIR] [--quick] [--wide | --wider] [--loop]
#
# Sets: synthetic room / office / corridor-turns (150 frames, keyframe every
# 5; seed 1 and the held-out seed 11, plus loop60 600 frames at seed 11), TUM
# fr3/cabinet keyframes (every 1st and 2nd frame) and ICL office kt3 (every
# 1st and 3rd). --quick runs the real sets only; --wide adds the same real
# sequences started at other frames (cabinet every 2nd from frame 1, every
# 3rd from frames 0-2; ICL every 3rd from frames 1-2), so that a change is
# not judged on one run of a system whose runs move with single settings,
# and prints the mean % of path over the real runs. --wider adds more still:
# cabinet every 1st from frames 1-3, every 2nd from 2-3, every 3rd from 3-5,
# and synthetic seeds 2-5 (18 real runs, 19 synthetic): the ten --wide runs
# flattered the system (docs/experiments/slam_figures.md, 2026-12-18).
# --loop adds the whole synthetic loop60 corridor (1900 frames, every 5th,
# seed 11: 63 m, back past its start, where loop closure acts), printed
# apart from the means (its generation takes ~1.5 min).
# Needs build/apps/popslam and
# ../shared/data (POPSLAM_SHARED_DIR overrides). Prints one line per run.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="$here/build/apps/popslam"
data="${POPSLAM_SHARED_DIR:-$here/../shared}/data"
work="${TMPDIR:-/tmp}/popslam_slam_figures"
config=""
quick=0
wide=0
wider=0
loop=0
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --quick) quick=1; shift ;;
    --wide) wide=1; shift ;;
    --wider) wide=1; wider=1; shift ;;
    --loop) loop=1; shift ;;
    *) echo "usage: $0 [--config FILE] [--work DIR] [--quick] [--wide | --wider] [--loop]" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "error: $bin not built (cmake --build build)" >&2; exit 2; }
[ -d "$data" ] || { echo "error: $data not found (set POPSLAM_SHARED_DIR)" >&2; exit 2; }
mkdir -p "$work"
cfg=()
[ -n "$config" ] && cfg=(--config "$config")

# "rmse_m pct_of_path (se3-aligned rmse)" of a run against its ground truth.
ate() {
  "$bin" eval ate --gt "$1" --est "$2" --align none |
    awk '$1 == "rmse" {r = $2} $1 == "gt_length" {l = $2} END {printf "%.3f m %.1f %%", r, (l > 0 ? 100 * r / l : 0)}'
  # The same after a rigid alignment: what is left once the first GT pose's
  # own error (TUM cabinet keyframe 0: 1.3 deg in yaw) no longer counts.
  "$bin" eval ate --gt "$1" --est "$2" --align se3 | awk '$1 == "rmse" {printf " (se3-aligned %.3f m)", $2}'
}

# "depth ... | normals ..." of a run's map against the GT depth: dataset camera out.
map_figures() {
  local depth planes
  depth=$("$bin" eval-depth --dataset "$1" --camera "$2" --pred "$3/depth" 2> /dev/null |
    awk '$1 == "mean_abs_error" {e = $2} $1 == "within_0.1m" {w = $2} END {printf "%.3f m, %.1f %% within 0.1 m", e, w}')
  planes=$("$bin" eval-planes --dataset "$1" --camera "$2" --run "$3" 2> /dev/null |
    awk '$1 == "mean_normal_error" {m = $2} $1 == "median_normal_error" {d = $2} END {printf "%.2f / %.2f deg", m, d}')
  echo "depth $depth | normals mean/median $planes"
}

run_synth() {  # preset frames seed
  local p=$1 n=$2 s=$3 d="$work/synth_s$3/$1_$2" o="$work/out_s$3_$1_$2"
  [ -f "$d/groundtruth.txt" ] || "$bin" synth --preset "$p" --frames "$n" --seed "$s" --out "$d" > /dev/null 2>&1
  "$bin" run --dataset "$d" --camera "$d/calib.yaml" --masks "$d/masks" --init-from-gt --keyframe-every 5 \
    "${cfg[@]}" --out "$o" --no-progress > "$o.log" 2>&1
  local a
  a=$(ate "$d/groundtruth.txt" "$o/trajectory.txt")
  synth_pct+=("$(echo "$a" | awk '{print $3}')")
  echo "synth seed $s $p$([ "$n" = 150 ] || echo " ($n frames)"): ATE $a | $(map_figures "$d" "$d/calib.yaml" "$o")"
}

synth_pct=()
real_pct=()
run_real() {  # name folder camera every [first]
  local first=${5:-0}
  local o="$work/out_$1_$4" label="$1 every $4"
  if [ "$first" != 0 ]; then o="${o}_from$first"; label="$label from frame $first"; fi
  "$bin" run --dataset "$data/$2" --camera "$3" --init-from-gt --keyframe-every "$4" --first-frame "$first" "${cfg[@]}" \
    --out "$o" --no-progress > "$o.log" 2>&1
  local a
  a=$(ate "$o/groundtruth_keyframes.txt" "$o/trajectory.txt")
  real_pct+=("$(echo "$a" | awk '{print $3}')")
  echo "$label: ATE $a | $(map_figures "$data/$2" "$3" "$o")"
}

if [ "$quick" = 0 ]; then
  for s in 1 11; do
    for p in room office corridor-turns; do run_synth "$p" 150 "$s"; done
  done
  run_synth loop60 600 11
  if [ "$wider" = 1 ]; then
    for s in 2 3 4 5; do
      for p in room office corridor-turns; do run_synth "$p" 150 "$s"; done
    done
  fi
fi
run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 1
run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 2
run_real icl icl_office_kt3 icl 1
run_real icl icl_office_kt3 icl 3
if [ "$wide" = 1 ]; then
  run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 2 1
  for f in 0 1 2; do run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 3 "$f"; done
  for f in 1 2; do run_real icl icl_office_kt3 icl 3 "$f"; done
fi
if [ "$wider" = 1 ]; then
  for f in 1 2 3; do run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 1 "$f"; done
  for f in 2 3; do run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 2 "$f"; done
  for f in 3 4 5; do run_real cabinet tum_fr3_cabinet_keyframes tum-fr3 3 "$f"; done
fi
if [ "$loop" = 1 ]; then
  n_synth=${#synth_pct[@]}
  run_synth loop60 1900 11
  synth_pct=("${synth_pct[@]:0:$n_synth}")  # not in the mean
fi
if [ "${#synth_pct[@]}" -gt 0 ]; then
  printf '%s\n' "${synth_pct[@]}" | awk '{s += $1; n++} END {printf "synthetic runs: %d, mean ATE %.1f %% of path\n", n, s / n}'
fi
printf '%s\n' "${real_pct[@]}" | awk '{s += $1; n++} END {printf "real runs: %d, mean ATE %.1f %% of path\n", n, s / n}'
