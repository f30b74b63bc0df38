#!/usr/bin/env bash
# Installs what is needed, builds the release binary and starts the main job.
# Until `skytopia serve` exists this is the most complete thing the project has: the scene catalogue,
# the default scene generated from its seed, a camera view and the top-down map of it rendered, and
# the expert flown through sampled episodes with the paper's evaluation protocol.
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
"$bin" episodes sample --scene indoor-01 --count 10 --seed 0 --out build/indoor-01-episodes.json
"$bin" eval --agent expert --episodes build/indoor-01-episodes.json --modes point,image,free \
  --seeds 0,1,2 --out build/eval-expert
