#!/usr/bin/env bash
# Installs every Debian package popslam needs (as root, Debian 12) and the
# report viewer's JavaScript libraries (npm ci in web/), configures and
# builds in ./build, then runs the main job on a bundled example.
# Idempotent: packages already present, an up-to-date web/node_modules and an
# up-to-date build are skipped.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  libceres-dev libsuitesparse-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev
  python3 python3-onnx python3-numpy
  chromium
)
# Node and npm for web/ (the report viewer's libraries, the browser test's
# driver): Debian's unless some node is installed already.
command -v npm > /dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The report viewer's libraries, pinned by web/package-lock.json; CMake
# embeds them in the binary, so they must be there before configuring.
if [ ! -f web/node_modules/.package-lock.json ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
  echo "setup: npm ci in web/"
  (cd web && npm ci --no-audit --no-fund)
fi

JOBS="${JOBS:-$(nproc)}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$JOBS"

# Main job on a bundled example (see README).
bash scripts/example.sh
