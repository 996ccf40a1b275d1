#!/usr/bin/env bash
# Replays hostile inputs against the popslam binary, as a user who gets
# everything wrong would: missing, empty, garbage, truncated and huge files,
# directories for files, NaN / inf / out-of-range numbers on the command line
# and in YAML, wrong image sizes, ground truth that cannot be used.
#
# Each probe is bounded by a timeout and has one expected outcome:
#   refuse NAME  exit 2 and an `error:` line that contains NAME (the file, with
#                its line where there is one, or the command-line option)
#   run          exit 0, and no NaN / inf in the text outputs it wrote
#   skip NAME    as run, and a warning line that names NAME (what was skipped)
# Anything else is a failure: a crash (another exit code or a signal), a hang
# (the timeout), a refusal that does not name what was wrong, a non-finite
# number in an output. Prints one line per failure and a summary; exits 1 if
# any probe failed.
#
#   scripts/probe_sweep.sh [BIN] [WORK]    (defaults: build/apps/popslam, build/probe_sweep)
#   PROBE_TIMEOUT=60 (seconds per probe)
set -uo pipefail
BIN=$(realpath "${1:-build/apps/popslam}")
WORK=${2:-build/probe_sweep}
TIMEOUT=${PROBE_TIMEOUT:-60}
rm -rf "$WORK" && mkdir -p "$WORK" && WORK=$(realpath "$WORK")
cd "$WORK" || exit 1

probes=0 failures=0 refusals=0 runs=0 crashes=0 hangs=0 nonfinite=0 unnamed=0
fail() {
  echo "FAIL [$1]: $2"
  failures=$((failures + 1))
}

# probe ID refuse NAME -- CMD...  |  probe ID run -- CMD...  |  probe ID skip NAME -- CMD...
probe() {
  local id=$1 expect=$2 name="" out_dir=""
  shift 2
  if [ "$expect" = refuse ] || [ "$expect" = skip ]; then name=$1 && shift; fi
  [ "$1" = "--" ] && shift
  probes=$((probes + 1))
  timeout --kill-after=5 "$TIMEOUT" "$@" >"$id.stdout" 2>"$id.stderr"
  local rc=$?
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
    hangs=$((hangs + 1)) && fail "$id" "no answer within ${TIMEOUT} s: $*"
    return
  fi
  if [ $rc -ne 0 ] && [ $rc -ne 2 ]; then
    crashes=$((crashes + 1)) && fail "$id" "exit $rc: $* :: $(tail -c 300 "$id.stderr")"
    return
  fi
  if [ "$expect" = refuse ]; then
    local err
    err=$(grep -a -m1 '^error: ' "$id.stderr")
    if [ $rc -ne 2 ]; then
      fail "$id" "accepted (exit 0), expected a refusal naming '$name': $*"
    elif ! grep -qF -- "$name" <<<"$err"; then
      unnamed=$((unnamed + 1)) && fail "$id" "refusal does not name '$name': ${err:-$(tail -c 300 "$id.stderr")}"
    else
      refusals=$((refusals + 1))
    fi
    return
  fi
  if [ $rc -ne 0 ]; then
    fail "$id" "refused, expected to run: $(grep -m1 '^error: ' "$id.stderr")"
    return
  fi
  runs=$((runs + 1))
  if [ "$expect" = skip ] && ! grep -a 'warn' "$id.stderr" | grep -qF -- "$name"; then
    fail "$id" "no warning names '$name': $(grep -a -m1 warn "$id.stderr")"
  fi
  # Every output folder the command named (--out DIR) is scanned for non-finite numbers.
  local prev="" a
  for a in "$@"; do
    if [ "$prev" = "--out" ] && [ -d "$a" ]; then out_dir=$a; fi
    prev=$a
  done
  if [ -n "$out_dir" ]; then
    local bad
    bad=$(grep -rliwE -- 'nan|-?inf(inity)?' --include='*.txt' "$out_dir" 2>/dev/null)
    bad+=$(grep -rlE -- '(: |\[|, )null[],}]|NaN|Infinity' --include='planes.json' "$out_dir" 2>/dev/null)
    if [ -n "$bad" ]; then nonfinite=$((nonfinite + 1)) && fail "$id" "non-finite numbers in $bad"; fi
  fi
}

# --- a small sequence to break -----------------------------------------------
"$BIN" synth --preset room --frames 12 --width 160 --image-height 120 --out seq >/dev/null 2>&1 ||
  { echo "probe_sweep: cannot render the test sequence"; exit 1; }
CAM=seq/calib.yaml
# fresh copy of the sequence: copy NAME
copy() { rm -rf "$1" && cp -r seq "$1"; }
RUN=("$BIN" run --camera "$CAM" --init-from-gt --keyframe-every 3 --no-progress)
CRUN=("$BIN" run --init-from-gt --keyframe-every 3 --no-progress)  # --camera given by the probe
MRUN=("$BIN" run --camera "$CAM" --keyframe-every 3 --no-progress)  # started from the vanishing points

probe base run -- "${RUN[@]}" --dataset seq --masks seq/masks --out o_base
probe base_vp run -- "${MRUN[@]}" --dataset seq --masks seq/masks --out o_base_vp

# --- sequence lists ----------------------------------------------------------
copy s1 && rm s1/rgb.txt
probe rgb_missing refuse s1 -- "${RUN[@]}" --dataset s1 --format tum --out o1
copy s2 && : >s2/rgb.txt
probe rgb_empty refuse s2/rgb.txt -- "${RUN[@]}" --dataset s2 --out o2
copy s3 && head -c 3000 /dev/urandom >s3/rgb.txt
probe rgb_garbage refuse s3/rgb.txt -- "${RUN[@]}" --dataset s3 --format tum --out o3
copy s4 && sed -i '5s/^[0-9.]*/nan/' s4/rgb.txt
probe rgb_nan_stamp refuse s4/rgb.txt:5 -- "${RUN[@]}" --dataset s4 --out o4
copy s5 && sed -i '5s/^[0-9.]*/1e300/' s5/rgb.txt
probe rgb_huge_stamp refuse s5/rgb.txt -- "${RUN[@]}" --dataset s5 --out o5
copy s6 && sed -i '6s/ .*/ rgb\/nothing.png/' s6/rgb.txt
probe rgb_one_missing skip rgb/nothing.png -- "${RUN[@]}" --dataset s6 --out o6
copy s7 && sed -i '4~2d' s7/depth.txt
probe depth_every_other run -- "${RUN[@]}" --dataset s7 --out o7
copy s8 && sed -i '/^[0-9]/d' s8/depth.txt
probe depth_comment_only run -- "${RUN[@]}" --dataset s8 --out o8
copy s9 && awk '/^#/ {print; next} {printf "%.6f %s\n", $1 + 1000, $2}' seq/depth.txt >s9/depth.txt
probe depth_no_overlap run -- "${RUN[@]}" --dataset s9 --out o9
copy s10 && rm "s10/depth/$(ls s10/depth | sed -n 4p)"
probe depth_image_missing skip s10/depth.txt -- "${RUN[@]}" --dataset s10 --out o10
copy s11 && f=$(ls s11/rgb | sed -n 7p) && head -c 2000 "seq/rgb/$f" >"s11/rgb/$f"
probe rgb_truncated_png skip "s11/rgb/$f" -- "${RUN[@]}" --dataset s11 --out o11
copy s12 && f=$(ls s12/rgb | sed -n 7p) && : >"s12/rgb/$f"
probe rgb_empty_png skip "s12/rgb/$f" -- "${RUN[@]}" --dataset s12 --out o12
copy s13 && f=$(ls s13/rgb | sed -n 7p) && head -c 5000 /dev/urandom >"s13/rgb/$f"
probe rgb_garbage_png skip "s13/rgb/$f" -- "${RUN[@]}" --dataset s13 --out o13
copy s14 && f=$(ls s14/rgb | sed -n 1p) && rm "s14/rgb/$f" && mkdir "s14/rgb/$f"
probe rgb_directory skip "s14/rgb/$f" -- "${RUN[@]}" --dataset s14 --out o14
copy s15 && for f in s15/rgb/*; do head -c 10 "$f" >"$f.tmp" && mv "$f.tmp" "$f"; done
probe rgb_all_broken refuse s15 -- "${RUN[@]}" --dataset s15 --out o15
probe dataset_missing refuse nowhere -- "${RUN[@]}" --dataset nowhere --out o16
mkdir -p empty_dir
probe dataset_empty refuse empty_dir -- "${RUN[@]}" --dataset empty_dir --out o17

# --- ground truth ------------------------------------------------------------
copy g1 && sed -i '3s/ [^ ]*/ abc/' g1/groundtruth.txt
probe gt_garbage_line refuse g1/groundtruth.txt:3 -- "${RUN[@]}" --dataset g1 --out og1
copy g2 && sed -i '3s/ [^ ]*/ nan/' g2/groundtruth.txt
probe gt_nan refuse g2/groundtruth.txt:3 -- "${RUN[@]}" --dataset g2 --out og2
copy g3 && awk '/^#/ {print; next} {printf "%s %.17g %.17g %s %s %s %s %s\n", $1, $2 + 1e12, $3, $4, $5, $6, $7, $8}' \
  seq/groundtruth.txt >g3/groundtruth.txt
probe gt_far_1e12 refuse g3/groundtruth.txt:2 -- "${RUN[@]}" --dataset g3 --out og3
copy g4 && awk '/^#/ {print; next} {printf "%s %.17g %.17g %s %s %s %s %s\n", $1, $2 + 1e20, $3, $4, $5, $6, $7, $8}' \
  seq/groundtruth.txt >g4/groundtruth.txt
probe gt_far_1e20 refuse g4/groundtruth.txt:2 -- "${RUN[@]}" --dataset g4 --out og4
copy g5 && sed -i '3s/\( [^ ]*\)\{4\}$/ 0 0 0 0/' g5/groundtruth.txt
probe gt_zero_quaternion refuse g5/groundtruth.txt:3 -- "${RUN[@]}" --dataset g5 --out og5
copy g6 && awk '/^#/ {print; next} {printf "%.9f %s %s %s %s %s %s %s\n", $1 + 1000, $2, $3, $4, $5, $6, $7, $8}' \
  seq/groundtruth.txt >g6/groundtruth.txt
probe gt_no_overlap refuse g6 -- "${RUN[@]}" --dataset g6 --out og6

# --- calibration -------------------------------------------------------------
calib() { sed "s/^$1:.*/$1: $2/" "$CAM" >"$3"; }
calib fx 1e-300 c_fx_tiny.yaml && probe cam_fx_tiny refuse c_fx_tiny.yaml:2 -- "${CRUN[@]}" --camera c_fx_tiny.yaml --dataset seq --out oc
calib fx 1e300 c_fx_huge.yaml && probe cam_fx_huge refuse c_fx_huge.yaml:2 -- "${CRUN[@]}" --camera c_fx_huge.yaml --dataset seq --out oc
calib fx nan c_fx_nan.yaml && probe cam_fx_nan refuse c_fx_nan.yaml:2 -- "${CRUN[@]}" --camera c_fx_nan.yaml --dataset seq --out oc
calib cx -5000 c_cx.yaml && probe cam_cx_far refuse c_cx.yaml:4 -- "${CRUN[@]}" --camera c_cx.yaml --dataset seq --out oc
calib width 1e12 c_w.yaml && probe cam_width_huge refuse c_w.yaml:6 -- "${CRUN[@]}" --camera c_w.yaml --dataset seq --out oc
calib width 320 c_w2.yaml && probe cam_wrong_size refuse seq/rgb -- "${CRUN[@]}" --camera c_w2.yaml --dataset seq --out oc
{ cat "$CAM" && echo "fx: 100"; } >c_dup.yaml && probe cam_duplicate_key refuse c_dup.yaml:8 -- "${CRUN[@]}" --camera c_dup.yaml --dataset seq --out oc
: >c_empty.yaml && probe cam_empty refuse c_empty.yaml -- "${CRUN[@]}" --camera c_empty.yaml --dataset seq --out oc
head -c 2000 /dev/urandom >c_garbage.yaml && probe cam_garbage refuse c_garbage.yaml -- "${CRUN[@]}" --camera c_garbage.yaml --dataset seq --out oc
probe cam_directory refuse empty_dir -- "${CRUN[@]}" --camera empty_dir --dataset seq --out oc
probe cam_missing refuse no_calib.yaml -- "${CRUN[@]}" --camera no_calib.yaml --dataset seq --out oc

# --- run configuration -------------------------------------------------------
cfg() { printf '%b' "$2" >"$1"; }
cfg k1.yaml 'optimisation:\n  final_iterations: 2000000000\n' && probe cfg_iterations refuse k1.yaml:2 -- "${RUN[@]}" --config k1.yaml --dataset seq --out ok
cfg k2.yaml 'odometry:\n  features:\n    max_features: 2000000000\n' && probe cfg_features refuse k2.yaml:3 -- "${RUN[@]}" --config k2.yaml --dataset seq --out ok
cfg k3.yaml 'motion:\n  sigma_translation: .inf\n' && probe cfg_inf refuse k3.yaml:2 -- "${RUN[@]}" --config k3.yaml --dataset seq --out ok
cfg k4.yaml 'motion:\n  sigma_translation: -1\n' && probe cfg_negative refuse k4.yaml:2 -- "${RUN[@]}" --config k4.yaml --dataset seq --out ok
cfg k5.yaml 'keyframes:\n  every: 0\n  every: 3\n' && probe cfg_duplicate refuse k5.yaml:3 -- "${RUN[@]}" --config k5.yaml --dataset seq --out ok
cfg k6.yaml 'loop_closure:\n  ratoi: 0.9\n' && probe cfg_unknown_key refuse k6.yaml:2 -- "${RUN[@]}" --config k6.yaml --dataset seq --out ok
cfg k7.yaml 'odometry: [1, 2\n' && probe cfg_syntax refuse k7.yaml -- "${RUN[@]}" --config k7.yaml --dataset seq --out ok
cfg k8.yaml 'loop_closure:\n  appearance: true\n  vocabulary: k7.yaml\n' && probe cfg_bad_vocabulary refuse k7.yaml -- "${RUN[@]}" --config k8.yaml --dataset seq --out ok
head -c 2000 /dev/urandom >k9.yaml && probe cfg_garbage refuse k9.yaml -- "${RUN[@]}" --config k9.yaml --dataset seq --out ok
probe cfg_directory refuse empty_dir -- "${RUN[@]}" --config empty_dir --dataset seq --out ok
cfg k10.yaml 'segment:\n  backend: nonsense\n' && probe cfg_bad_enum refuse k10.yaml:2 -- "${RUN[@]}" --config k10.yaml --dataset seq --out ok

# --- command-line numbers ----------------------------------------------------
probe cli_keyframe_every_0 refuse --keyframe-every -- "$BIN" run --dataset seq --camera "$CAM" --keyframe-every -3 --out oc
probe cli_camera_height_neg refuse --camera-height -- "$BIN" run --dataset seq --camera "$CAM" --camera-height -1 --out oc
probe cli_camera_height_nan refuse --camera-height -- "$BIN" run --dataset seq --camera "$CAM" --camera-height nan --out oc
probe cli_first_frame_past refuse seq -- "${RUN[@]}" --dataset seq --first-frame 50 --out oc
IMG=seq/rgb/$(ls seq/rgb | head -1)
for opt in --pitch --roll --height; do
  for v in nan inf; do
    probe "popup${opt}_$v" refuse "$opt" -- "$BIN" popup --image "$IMG" --camera "$CAM" --height 1 --roll 0 --pitch 10 "$opt" "$v" --out op
  done
done
probe popup_height_0 refuse --height -- "$BIN" popup --image "$IMG" --camera "$CAM" --height 0 --roll 0 --pitch 10 --out op
probe popup_cloud_step refuse --cloud-step -- "$BIN" popup --image "$IMG" --camera "$CAM" --pose-from-vp --cloud-step 0 --out op
probe popup_ceiling_height refuse --ceiling-height -- "$BIN" popup --image "$IMG" --camera "$CAM" --pose-from-vp --ceiling-height -2 --out op
probe popup_image_missing refuse none.png -- "$BIN" popup --image none.png --camera "$CAM" --pose-from-vp --out op
head -c 2000 "$IMG" >trunc.png && probe popup_image_truncated refuse trunc.png -- "$BIN" popup --image trunc.png --camera "$CAM" --pose-from-vp --out op
probe popup_mask_missing refuse none_mask.png -- "$BIN" popup --image "$IMG" --camera "$CAM" --pose-from-vp --mask none_mask.png --out op
probe synth_frames_neg refuse --frames -- "$BIN" synth --preset room --frames -1 --out os
probe synth_width_0 refuse --width -- "$BIN" synth --preset room --width 0 --out os
probe synth_speed_nan refuse --speed -- "$BIN" synth --preset room --speed nan --out os
probe synth_preset_bad refuse nonsense -- "$BIN" synth --preset nonsense --out os

# --- masks and odometry ------------------------------------------------------
copy m1 && f=$(ls m1/masks | sed -n 7p) && head -c 100 "seq/masks/$f" >"m1/masks/$f"
probe mask_truncated skip "m1/masks/$f" -- "${RUN[@]}" --dataset m1 --masks m1/masks --out om1
probe masks_missing_dir refuse no_masks -- "${RUN[@]}" --dataset seq --masks no_masks --out om2
awk '/^#/ {next} {printf "%.9f %s %s %s %s %s %s %s\n", $1 + 1000, $2, $3, $4, $5, $6, $7, $8}' seq/groundtruth.txt >odo_far.txt
probe odometry_no_overlap refuse odo_far.txt -- "${RUN[@]}" --dataset seq --odometry odo_far.txt --out oo
probe odometry_missing refuse no_odo.txt -- "${RUN[@]}" --dataset seq --odometry no_odo.txt --out oo

# --- outputs -----------------------------------------------------------------
probe out_empty refuse --out -- "${RUN[@]}" --dataset seq --out ""
: >a_file && probe out_is_file refuse a_file -- "${RUN[@]}" --dataset seq --out a_file

# --- evaluation --------------------------------------------------------------
awk '/^#/ {next} {printf "%s 1 2 3 0 0 0 1\n", $1}' seq/groundtruth.txt >gt_still.txt
probe ate_degenerate_sim3 refuse gt_still.txt -- "$BIN" eval ate --gt gt_still.txt --est o_base/trajectory.txt --align sim3
probe rpe_still_metres refuse gt_still.txt -- "$BIN" eval rpe --gt seq/groundtruth.txt --est gt_still.txt --delta 0.5 --delta-unit m
probe ate_missing refuse none.txt -- "$BIN" eval ate --gt none.txt --est o_base/trajectory.txt
head -c 3000 /dev/urandom >est_garbage.txt
probe ate_garbage refuse est_garbage.txt -- "$BIN" eval ate --gt seq/groundtruth.txt --est est_garbage.txt
{ head -3 o_base/trajectory.txt && echo "9.9 nan 0 0 0 0 0 1"; } >est_nan.txt
probe ate_nan refuse est_nan.txt:4 -- "$BIN" eval ate --gt seq/groundtruth.txt --est est_nan.txt
probe ate_no_overlap refuse odo_far.txt -- "$BIN" eval ate --gt seq/groundtruth.txt --est odo_far.txt
probe eval_depth_missing refuse no_pred -- "$BIN" eval-depth --dataset seq --camera "$CAM" --pred no_pred
probe ate_ok run -- "$BIN" eval ate --gt seq/groundtruth.txt --est o_base/trajectory.txt --align sim3

echo "probe_sweep: $probes probes: $refusals refused as expected, $runs ran (skips with a warning among them); failures $failures" \
  "(crashes $crashes, hangs $hangs, non-finite outputs $nonfinite, refusals not naming the input $unnamed)"
[ $failures -eq 0 ]
