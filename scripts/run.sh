#!/usr/bin/env bash
# Installs what is needed, builds the release binary and starts the main job: the ground station,
# `skytopia serve`, on http://127.0.0.1:8080 with the default scene (generated from its seed on the
# first run) and the default agent. Ctrl-C stops it. Extra arguments go to `skytopia serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build_web.sh
cmake --workflow --preset release
bin=build/bin/skytopia
"$bin" --version
"$bin" scene generate indoor-01
exec "$bin" serve "$@"
