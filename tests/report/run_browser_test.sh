#!/usr/bin/env bash
# ctest report_browser: a report of a short synthetic room run, opened in
# headless Chromium by browser_check.mjs; the map's screenshot is kept as
# SCREENSHOT (the CI artefact). Then the same run without cloud.ply and
# stats.json: the report must say so and still draw the rest.
# Usage: run_browser_test.sh POPSLAM_BIN WORK_DIR SCREENSHOT NODE_MODULES
set -euo pipefail
BIN=$1 WORK=$2 SHOT=$3 MODULES=$4
HERE=$(cd "$(dirname "$0")" && pwd)
CHROMIUM=${POPSLAM_CHROMIUM:-/usr/bin/chromium}
# Skipped (ctest SKIP_RETURN_CODE 77), not failed, where the browser or the
# driver is not installed: scripts/setup.sh installs both.
# POPSLAM_REQUIRE_BROWSER=1 (CI) makes a missing piece a failure instead.
if [ ! -x "$CHROMIUM" ] || ! command -v node > /dev/null || [ ! -d "$MODULES/playwright-core" ]; then
  echo "skip: needs $CHROMIUM, node and $MODULES/playwright-core (scripts/setup.sh installs them)"
  [ "${POPSLAM_REQUIRE_BROWSER:-0}" = 1 ] && exit 1
  exit 77
fi
rm -rf "$WORK"
mkdir -p "$WORK"
"$BIN" synth --preset room --frames 30 --out "$WORK/room" > "$WORK/synth.log" 2>&1
"$BIN" run --dataset "$WORK/room" --camera "$WORK/room/calib.yaml" --masks "$WORK/room/masks" --init-from-gt \
  --keyframe-every 3 --no-progress --out "$WORK/run" > "$WORK/run.log" 2>&1
"$BIN" report "$WORK/run" --dataset "$WORK/room"
POPSLAM_NODE_MODULES=$MODULES POPSLAM_CHROMIUM=$CHROMIUM node "$HERE/browser_check.mjs" "$WORK/run/report.html" "$SHOT"
cp -r "$WORK/run" "$WORK/partial"
rm "$WORK/partial/cloud.ply" "$WORK/partial/stats.json" "$WORK/partial/report.html"
"$BIN" report "$WORK/partial"
POPSLAM_NODE_MODULES=$MODULES POPSLAM_CHROMIUM=$CHROMIUM node "$HERE/browser_check.mjs" "$WORK/partial/report.html" \
  "$WORK/partial_screenshot.png" topview,ate,rpe "missing cloud.ply"
