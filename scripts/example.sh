#!/usr/bin/env bash
# The main job on a bundled example; needs only a built ./build.
#  1. renders a short synthetic low-texture room (no external data needed),
#  2. runs Pop-up Plane SLAM on it, started from the first ground-truth pose,
#  3. scores trajectory, depth and planes against the exact ground truth,
#  4. writes the run's HTML report (3D map, plots, keyframes),
#  5. with ../shared present, also scores the shared TUM trajectories.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${POPSLAM_BIN:-build/apps/popslam}  # override to use another build dir
OUT=${POPSLAM_OUT:-build/example}
mkdir -p "$OUT"

SEQ=$OUT/room
RUN=$OUT/run
echo "example: synthetic room -> $SEQ"
$BIN synth --preset room --frames 60 --out "$SEQ"
echo "example: Pop-up Plane SLAM -> $RUN"
$BIN run --dataset "$SEQ" --camera "$SEQ/calib.yaml" --masks "$SEQ/masks" \
         --init-from-gt --keyframe-every 5 --no-progress --out "$RUN"
echo "example: the map and trajectory from above: $RUN/topdown.png"
echo "example: ATE of the keyframe trajectory (no alignment)"
$BIN eval ate --gt "$SEQ/groundtruth.txt" --est "$RUN/trajectory.txt" --align none
echo "example: depth of the final map against the rendered depth"
$BIN eval-depth --dataset "$SEQ" --camera "$SEQ/calib.yaml" --pred "$RUN/depth"
echo "example: the HTML report (open it in a browser; it needs no network)"
$BIN report "$RUN" --dataset "$SEQ"

if [ -d ../shared/data/trajectories ]; then
  T=../shared/data/trajectories
  echo "example: ATE of RGBD-SLAM on TUM fr1/xyz"
  $BIN eval ate --gt $T/freiburg1_xyz-groundtruth.txt \
                --est $T/freiburg1_xyz-rgbdslam.txt --align se3
  echo "example: RPE (1 s) of RGBD-SLAM on TUM fr1/xyz"
  $BIN eval rpe --gt $T/freiburg1_xyz-groundtruth.txt \
                --est $T/freiburg1_xyz-rgbdslam.txt --delta 1 --delta-unit s
  echo "example: ATE of monocular ORB-SLAM keyframes on TUM fr2/desk (scale unknown: sim3)"
  $BIN eval ate --gt $T/fr2_desk_groundtruth.txt \
                --est $T/fr2_desk_ORB_kf_mono.txt --align sim3
fi
