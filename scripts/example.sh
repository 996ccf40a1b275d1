#!/usr/bin/env bash
# The main job on a bundled example; needs only a built ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${POPSLAM_BIN:-build/apps/popslam}  # override to use another build dir
OUT=${POPSLAM_OUT:-build/example}
mkdir -p "$OUT"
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
