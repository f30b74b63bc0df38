#!/usr/bin/env bash
# Installs what is needed, builds the release binary and starts the main job.
# Until `skytopia serve` exists this is the most complete thing the project has: the scene catalogue,
# and the default scene generated from its seed and inspected.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --workflow --preset release
bin=build/bin/skytopia
"$bin" --version
"$bin" scene list
"$bin" scene generate indoor-01
