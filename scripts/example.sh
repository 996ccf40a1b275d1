#!/usr/bin/env bash
# The main job on a bundled example; needs only a built ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=build/apps/popslam
OUT=build/example
mkdir -p "$OUT"
if [ -d ../shared/data/trajectories ]; then
  echo "example: ATE of RGBD-SLAM on TUM fr1/xyz"
  $BIN eval ate --gt ../shared/data/trajectories/freiburg1_xyz-groundtruth.txt \
                --est ../shared/data/trajectories/freiburg1_xyz-rgbdslam.txt --align se3
fi
