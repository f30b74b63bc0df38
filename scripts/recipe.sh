#!/usr/bin/env bash
# The recipe from an empty scene cache to a policy that sees (issue "Policies that see"): expert
# flights with DART noise and stop examples, f_phi pretraining, training, DAgger rounds that the
# expert labels, and the frozen OOD benchmark. Every stage resumes: run it again and it goes on
# where it stopped (collect skips closed shards, train resumes from its checkpoint). Run it in the
# background with a log, e.g.
#   setsid nohup bash scripts/recipe.sh all > runs/recipe.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  cat <<'USAGE'
Usage: scripts/recipe.sh STAGE [STAGE...]

Stages (in this order; each needs the ones above it):
  data      PER_SCENE expert flights per train scene, DART noise up to DART, into DATA
  encoder   pretrain f_phi for ENCODER_STEPS steps on DATA into RUNS/encoder.pt
  train     train CONFIG for STEPS steps on DATA into RUNS/round0
  dagger    ROUNDS DAgger rounds: round k flies RUNS/round(k-1)/deployed.pt (beta BETA) for
            DAGGER_PER_SCENE flights per scene into DATA, then trains RUNS/roundk from the
            previous round's weights on everything collected (STEPS more steps)
  eval      the last round on the frozen OOD benchmark (assets/benchmark/ood.json), point,
            image and free, seeds SEEDS, into RUNS/eval_ood (EPISODES: an episode file instead),
            and goal-follower on the same episodes into RUNS/eval_goal_follower
  probe     the goal-input probe of the last round on DATA into RUNS/probe_goals.txt
  bundle    the last round as assets/policy/skytopia.pt with its sidecar (scripts/bundle_policy.py,
            COMMIT the commit of the binary, default HEAD)
  all       every stage but bundle

Environment (defaults in brackets):
  SKYTOPIA [build/dev/bin/skytopia]  CONFIG [policy/configs/skytopia_vision.json]
  DATA [data/vision]  RUNS [runs/vision]  PER_SCENE [4]  DART [0.3]  ENCODER_STEPS [1200]
  STEPS [1500]  ROUNDS [1]  DAGGER_PER_SCENE [2]  BETA [0.5]  THREADS [2]  SEEDS [0,1,2]
  SCENES [every train scene: comma-separated ids]  EPISODES [the benchmark: an episode file]

The defaults fit the 3-hour budget on 2 cores by these rates (docs/data.md): 356 expert flights
(about 60 min at 360 an hour), f_phi (about 25 min), 1500 steps (about 35 min at 1.4 s a step),
178 DAgger flights (about 35 min) and 1500 more steps; evaluation comes on top.

A small run of every stage, to try it (a few minutes with a small CONFIG):
  skytopia episodes sample --scene indoor-07 --count 2 --out runs/pilot_episodes.json
  SCENES=indoor-01,urban-01 PER_SCENE=1 ENCODER_STEPS=20 STEPS=30 DAGGER_PER_SCENE=1 \
  EPISODES=runs/pilot_episodes.json SEEDS=0 RUNS=runs/pilot DATA=data/pilot \
  bash scripts/recipe.sh all
USAGE
}

B=${SKYTOPIA:-build/dev/bin/skytopia}
CONFIG=${CONFIG:-policy/configs/skytopia_vision.json}
DATA=${DATA:-data/vision}
RUNS=${RUNS:-runs/vision}
PER_SCENE=${PER_SCENE:-4}
DART=${DART:-0.3}
ENCODER_STEPS=${ENCODER_STEPS:-1200}
STEPS=${STEPS:-1500}
ROUNDS=${ROUNDS:-1}
DAGGER_PER_SCENE=${DAGGER_PER_SCENE:-2}
BETA=${BETA:-0.5}
THREADS=${THREADS:-2}
SEEDS=${SEEDS:-0,1,2}
SCENES=${SCENES:-}
EPISODES=${EPISODES:-}
scene_args=()
[ -z "$SCENES" ] || scene_args=(--scenes "$SCENES")

stage() { echo "== recipe: $* ($(date -u +%H:%M:%S))"; }

stage_data() {
  stage "data: $PER_SCENE flights per train scene into $DATA"
  "$B" collect --per-scene "$PER_SCENE" --dart "$DART" --out "$DATA" --threads "$THREADS" \
    "${scene_args[@]}"
}

stage_encoder() {
  stage "encoder: $ENCODER_STEPS steps"
  [ -f "$RUNS/encoder.pt" ] ||
    "$B" pretrain-encoder --config "$CONFIG" --data "$DATA" --out "$RUNS/encoder.pt" \
      --steps "$ENCODER_STEPS" --threads "$THREADS"
}

stage_train() {
  stage "train: round 0, $STEPS steps"
  "$B" train --config "$CONFIG" --data "$DATA" --out "$RUNS/round0" --steps "$STEPS" \
    --encoder "$RUNS/encoder.pt" --threads "$THREADS"
}

stage_dagger() {
  for k in $(seq 1 "$ROUNDS"); do
    local previous="$RUNS/round$((k - 1))"
    stage "dagger: round $k flies $previous/deployed.pt"
    "$B" collect --per-scene "$DAGGER_PER_SCENE" --round "$k" --dagger "$previous/deployed.pt" \
      --beta "$BETA" --dart "$DART" --out "$DATA" --threads "$THREADS" "${scene_args[@]}"
    stage "dagger: round $k trains on every round so far"
    if [ -f "$RUNS/round$k/checkpoint.pt" ]; then
      "$B" train --config "$CONFIG" --data "$DATA" --out "$RUNS/round$k" --steps "$STEPS" \
        --threads "$THREADS"
    else
      "$B" train --config "$CONFIG" --data "$DATA" --out "$RUNS/round$k" --steps "$STEPS" \
        --init "$previous/checkpoint.pt" --threads "$THREADS"
    fi
  done
}

stage_eval() {
  local last="$RUNS/round$ROUNDS" episodes=(--benchmark ood)
  [ -z "$EPISODES" ] || episodes=(--episodes "$EPISODES")
  stage "eval: $last on ${EPISODES:-the OOD benchmark}"
  "$B" eval --agent skytopia --checkpoint "$last/deployed.pt" "${episodes[@]}" \
    --modes point,image,free --seeds "$SEEDS" --threads "$THREADS" --out "$RUNS/eval_ood"
  "$B" eval --agent goal-follower "${episodes[@]}" --modes point,image,free --seeds "$SEEDS" \
    --threads "$THREADS" --out "$RUNS/eval_goal_follower"
}

stage_probe() {
  stage "probe: the goal inputs of $RUNS/round$ROUNDS"
  "$B" probe --checkpoint "$RUNS/round$ROUNDS/deployed.pt" --data "$DATA" --windows 2000 --goals |
    tee "$RUNS/probe_goals.txt"
}

stage_bundle() {
  stage "bundle: $RUNS/round$ROUNDS as assets/policy/skytopia.pt"
  python3 scripts/bundle_policy.py --commit "${COMMIT:-$(git rev-parse --short HEAD)}" \
    --runs "$RUNS" --data "$DATA" --round "$ROUNDS" --probe "$RUNS/probe_goals.txt"
}

[ $# -gt 0 ] || { usage; exit 2; }
for s in "$@"; do
  case "$s" in
    data | encoder | train | dagger | eval | probe | bundle) "stage_$s" ;;
    all) stage_data; stage_encoder; stage_train; stage_dagger; stage_eval; stage_probe ;;
    -h | --help) usage ;;
    *) echo "recipe: unknown stage '$s'" >&2; usage >&2; exit 2 ;;
  esac
done
