#!/usr/bin/env bash
# Samples the frozen benchmarks of assets/benchmark/ from the scene catalogue, writes their
# sidecars, and measures the reference agents on them. Run it again after a catalogue change
# (scene::kCatalogueVersion); each step overwrites what it writes.
#
# Usage: scripts/benchmark.sh sample|measure [SKYTOPIA=build/dev/bin/skytopia] [OUT=runs/benchmark]
#   sample   assets/benchmark/ood.json (40 episodes on each of the 5 OOD scenes) and val.json (5
#            on each of 20 train scenes), at the sampler's default difficulty (hard), each with
#            NAME.meta.json
#   measure  the expert and the goal follower on ood.json, every mode, seed 0 (neither draws
#            from its seed), into OUT/expert and OUT/goal-follower, and prints both tables
set -euo pipefail
cd "$(dirname "$0")/.."

B=${SKYTOPIA:-build/dev/bin/skytopia}
OUT=${OUT:-runs/benchmark}
DIR=assets/benchmark
OOD_SEED=2612
VAL_SEED=2613

# Every 4th train scene in catalogue order: 20 scenes, every family in proportion.
val_scenes() {
  "$B" scene list | awk '$3 == "train"' | awk 'NR % 4 == 1 { print $1 }' | head -n 20 | paste -sd, -
}

# sidecar NAME COMMAND...: runs the sampling command and writes NAME.meta.json beside the file.
sidecar() {
  local name=$1
  shift
  "$@"
  local commit
  commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  "$B" episodes info "$DIR/$name.json" --json |
    python3 -c '
import json, sys
info = json.load(sys.stdin)
meta = {"benchmark": sys.argv[1], "command": sys.argv[2], "commit": sys.argv[3],
        "catalogue_version": info["catalogue_version"], "difficulty": info["all"],
        "scenes": info["scenes"]}
json.dump(meta, open(sys.argv[4], "w"), indent=1)
print("wrote", sys.argv[4])' "$name" "skytopia ${*:2}" "$commit" \
      "$DIR/$name.meta.json"
}

step_sample() {
  mkdir -p "$DIR"
  sidecar ood "$B" episodes sample --split ood --count 40 --seed "$OOD_SEED" --out "$DIR/ood.json"
  # Open woodland has few hard pairs: vegetation-02 needs about 30000 tries for five.
  sidecar val "$B" episodes sample --scene "$(val_scenes)" --count 5 --seed "$VAL_SEED" \
    --max-attempts 50000 --out "$DIR/val.json"
}

step_measure() {
  for agent in expert goal-follower; do
    "$B" eval --agent "$agent" --benchmark ood --modes point,image,free --seeds 0 \
      --out "$OUT/$agent"
  done
}

case "${1:-}" in
  sample) step_sample ;;
  measure) step_measure ;;
  *) sed -n '2,12p' "$0"; exit 2 ;;
esac
