#!/usr/bin/env bash
# The monocular depth agent from an empty scene cache: expert flights (whose depth planes are the
# targets), the depth network, its depth-rule probe on held-out scenes, and reactive-mono flown
# beside goal-follower on OOD episodes; then map-mono and map-depth, which plan on a map of what
# they saw; then a Skytopia pilot trained to follow subgoals, flown by the planner of map-mono
# (skytopia-map). Every stage resumes (collect skips closed shards, train-depth and train resume
# from their files). Run it in the background with a log, e.g.
#   setsid nohup bash scripts/mono_depth.sh all > runs/depth/mono_depth.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  cat <<'USAGE'
Usage: scripts/mono_depth.sh STAGE [STAGE...]

Stages (in this order; each needs the ones above it):
  data     PER_SCENE expert flights per train scene, DART noise up to DART, into DATA
  depth    train-depth for STEPS steps on DATA into RUNS/depth.pt
  probe    the depth-rule probe of RUNS/depth.pt on its held-out scenes into RUNS/probe.txt
  eval     reactive-mono and goal-follower on EPISODES (default: the OOD benchmark), MODES,
           seed 0 (neither draws from its seed), into RUNS/eval_monoTAG and RUNS/eval_gfTAG,
           as SHARDS parallel shards merged into RUNS/eval_*TAG/table
  map      map-mono (on RUNS/depth.pt), map-depth and goal-follower the same way, into
           RUNS/eval_mapmonoTAG, RUNS/eval_mapdepthTAG and RUNS/eval_gfTAG; MODES [point]
  subgoal  Skytopia on DATA with subgoal goal vectors (policy/configs/skytopia_PILOT.json),
           SUBGOAL_STEPS steps, into RUNS/PILOT
  guided   skytopia-map (RUNS/PILOT's pilot, the bundled depth net's eyes), goal-follower-map
           and goal-follower the same way, into RUNS/eval_guidedTAG, RUNS/eval_gfmapTAG and
           RUNS/eval_gfTAG; MODES [point]
  bundle   RUNS/depth.pt as assets/depth/reactive-mono.pt, with its sidecar
  all      data, depth, probe, eval

Environment (defaults in brackets):
  SKYTOPIA [build/dev/bin/skytopia]  DATA [data/vision]  RUNS [runs/depth]  PER_SCENE [2]
  DART [0.3]  STEPS [3000]  MODES [free; point for map]  EPISODES [the benchmark]  SHARD_OF [1/1: all runs;
  I/N flies the runs r with r mod N = I]  SHARDS [2]  TAG []  SUBGOAL_STEPS [1200]
  PILOT [subgoal_reactive: the reactive agent's labels toward the subgoal; subgoal: the expert's]

At the rates of docs/data.md, 178 flights take about 40 minutes and 3000 steps about 15; the
subgoal pilot's 1200 steps take about 15.
USAGE
}

B=${SKYTOPIA:-build/dev/bin/skytopia}
DATA=${DATA:-data/vision}
RUNS=${RUNS:-runs/depth}
PER_SCENE=${PER_SCENE:-2}
DART=${DART:-0.3}
STEPS=${STEPS:-3000}
MODES=${MODES:-}
EPISODES=${EPISODES:-}
SHARD_OF=${SHARD_OF:-}
SHARDS=${SHARDS:-2}
TAG=${TAG:-}
SUBGOAL_STEPS=${SUBGOAL_STEPS:-1200}
PILOT=${PILOT:-subgoal_reactive}
mkdir -p "$RUNS"

stage() { echo "== mono_depth: $* ($(date -u +%H:%M:%S))"; }

stage_data() {
  stage "data: $PER_SCENE flights per train scene into $DATA"
  "$B" collect --per-scene "$PER_SCENE" --dart "$DART" --out "$DATA" --threads 2
}

stage_depth() {
  stage "depth: $STEPS steps into $RUNS/depth.pt"
  "$B" train-depth --data "$DATA" --out "$RUNS/depth.pt" --steps "$STEPS" --threads 2 |
    tee -a "$RUNS/depth.log"
}

stage_probe() {
  stage "probe: the rule on the depth of $RUNS/depth.pt"
  "$B" probe --checkpoint "$RUNS/depth.pt" --data "$DATA" --windows 4000 --depth-rule |
    tee "$RUNS/probe.txt"
}

# One agent on the episodes in SHARDS processes of one thread each, then one table.
fly() {
  local name=$1 out=$2
  shift 2
  local episodes=(--benchmark ood) pids=() parts=()
  [ -z "$EPISODES" ] || episodes=(--episodes "$EPISODES")
  for i in $(seq 0 $((SHARDS - 1))); do
    local shard=$i/$SHARDS
    if [ -n "$SHARD_OF" ]; then  # a slice of a slice: runs r ≡ I mod N, split SHARDS ways
      local n=${SHARD_OF#*/} k=${SHARD_OF%/*}
      shard=$((k + i * n))/$((n * SHARDS))
    fi
    "$B" eval --agent "$name" "$@" "${episodes[@]}" --modes "$MODES" --seeds 0 --threads 1 \
      --shard "$shard" --out "$out/shard$i" > "$out.shard$i.log" 2>&1 &
    pids+=($!)
    parts+=("$out/shard$i")
  done
  for p in "${pids[@]}"; do wait "$p"; done
  "$B" eval merge "${parts[@]}" --out "$out/table"
}

stage_eval() {
  MODES=${MODES:-free}
  stage "eval: reactive-mono and goal-follower, $MODES"
  mkdir -p "$RUNS/eval_mono$TAG" "$RUNS/eval_gf$TAG"
  fly reactive-mono "$RUNS/eval_mono$TAG" --checkpoint "$RUNS/depth.pt"
  fly goal-follower "$RUNS/eval_gf$TAG"
}

stage_map() {
  MODES=${MODES:-point}
  stage "map: map-mono, map-depth and goal-follower, $MODES"
  mkdir -p "$RUNS/eval_mapmono$TAG" "$RUNS/eval_mapdepth$TAG" "$RUNS/eval_gf$TAG"
  fly map-mono "$RUNS/eval_mapmono$TAG" --checkpoint "$RUNS/depth.pt"
  fly goal-follower "$RUNS/eval_gf$TAG"
  fly map-depth "$RUNS/eval_mapdepth$TAG"
}

stage_subgoal() {
  stage "subgoal: a Skytopia pilot on subgoal goal vectors ($PILOT), $SUBGOAL_STEPS steps"
  "$B" train --config "policy/configs/skytopia_$PILOT.json" --data "$DATA" --out "$RUNS/$PILOT" \
    --steps "$SUBGOAL_STEPS" --threads 2 | tee -a "$RUNS/$PILOT.log"
}

stage_guided() {
  MODES=${MODES:-point}
  stage "guided: skytopia-map, goal-follower-map and goal-follower, $MODES"
  mkdir -p "$RUNS/eval_guided$TAG" "$RUNS/eval_gfmap$TAG" "$RUNS/eval_gf$TAG"
  fly skytopia-map "$RUNS/eval_guided$TAG" --checkpoint "$RUNS/$PILOT/deployed.pt"
  fly goal-follower-map "$RUNS/eval_gfmap$TAG"
  fly goal-follower "$RUNS/eval_gf$TAG"
}

stage_bundle() {
  stage "bundle: $RUNS/depth.pt as assets/depth/reactive-mono.pt"
  python3 scripts/bundle_depth.py --commit "${COMMIT:-$(git rev-parse --short HEAD)}" \
    --runs "$RUNS" --data "$DATA" --out assets/depth/reactive-mono.json
}

[ $# -gt 0 ] || { usage; exit 2; }
for s in "$@"; do
  case "$s" in
    data | depth | probe | eval | map | subgoal | guided | bundle) "stage_$s" ;;
    all) stage_data; stage_depth; stage_probe; stage_eval ;;
    -h | --help) usage ;;
    *) echo "mono_depth: unknown stage '$s'" >&2; usage >&2; exit 2 ;;
  esac
done
