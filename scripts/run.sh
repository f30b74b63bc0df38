#!/usr/bin/env bash
# Installs what is needed, builds the release binary and starts the main job.
# Until `skytopia serve` exists this is the most complete thing the project has: the scene catalogue,
# the default scene generated from its seed, and a camera view and the top-down map of it rendered.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --workflow --preset release
bin=build/bin/skytopia
"$bin" --version
"$bin" scene list
"$bin" scene generate indoor-01
"$bin" scene render indoor-01 --pose 5,7,1.4,30 --out build/indoor-01-view.png --depth build/indoor-01-depth.png
"$bin" scene map indoor-01 --out build/indoor-01-map.png
