#!/usr/bin/env bash
# Installs every Debian package the project needs. Safe to run twice.
# Usage: scripts/setup.sh [--test]   (as root, or with sudo available)
#   --test also installs what the test suite needs beyond the build: Chromium for the browser tests,
#   numpy for the shard reader's test, and clang with libFuzzer for the fuzz targets.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev      # linear algebra (scene, SDF)
  libcli11-dev       # the skytopia command line
  nlohmann-json3-dev # scene.json and every JSON file
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev   # bench/
  libbullet-dev      # the quadrotor's rigid body (engine/physics)
  libboost-dev       # Boost.Beast/Asio: the ground station's HTTP and WebSocket server
  libsqlite3-dev     # the episode recorder
  zlib1g-dev         # CRC32 of MCAP records (server/mcap)
  libegl-dev libopengl-dev           # EGL + OpenGL 4.5 for the GL renderer
  libegl-mesa0 libgl1-mesa-dri       # Mesa's EGL and llvmpipe: GL without a GPU (CI)
  libopencv-imgcodecs-dev libopencv-imgproc-dev  # PNG and JPEG images
  libtorch-dev       # the policies (policy/): libtorch 1.13
  cyclonedds-dev cyclonedds-tools  # Cyclone DDS 0.10 and idlc: the DDS topics (server/dds)
  libopenblas0-openmp  # BLAS for libtorch: about 10x the reference BLAS on its layers
  ccache             # compiler cache outside the clone: a rebuild compiles only what changed
)
# The web client is built with Node.js and npm; a machine that has them already keeps its own.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  packages+=(nodejs npm)
fi
if [ "${1:-}" = "--test" ]; then
  packages+=(chromium)  # /usr/bin/chromium, driven by playwright-core in the browser tests
  packages+=(python3 python3-numpy)  # scripts/read_shards.py, run on collected shards by a test
  packages+=(clang libclang-rt-14-dev)  # libFuzzer: the fuzz preset (scripts/fuzz.sh)
fi

run_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
run_root apt-get update -q
run_root apt-get install -y -q --no-install-recommends "${packages[@]}"
