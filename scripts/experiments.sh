#!/usr/bin/env bash
# The paper's experiments on this platform, step by step, as docs/experiments/ reports them. Every
# step is resumable: run it again and it skips what is finished (train resumes from its checkpoint).
# Long steps belong in the background, e.g.
#   setsid nohup bash scripts/experiments.sh baselines > runs/baselines.log 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  cat <<'EOF'
Usage: scripts/experiments.sh STEP [STEP...]

Steps (in this order; each needs the ones above it):
  data        collect the 152 expert flights of the 89 train scenes into data/train
              (2 per indoor and urban scene, 1 per vegetation scene)
  ood         sample the 20 OOD episodes (4 per OOD scene, seed 0) into runs/ood
  encoder     pretrain f_phi for 1200 steps into runs/enc_flow/encoder.pt
  ablations   train the six Table 2 configs (STEPS steps, the pretrained f_phi) into
              runs/ablations/NAME, and evaluate each into runs/ablations/eval_NAME_sSTEPS
  baselines   train the six baselines (STEPS steps) into runs/baselines/NAME, and evaluate
              each into runs/baselines/eval_NAME_sSTEPS
  probes      the shortcut, displacement, depth and goal-input probes of each ablation run's
              latest checkpoint, 4 splits (paper Fig. 5a), into runs/ablations/probe_NAME.md,
              and a table of the displacement and depth scores (mean ± std over the splits) and
              of what the goal view and the goal vector add to the goal-input probe's score
  tables      print Table 2 and Table 1 (eval merge) from what is evaluated at STEPS so far

Environment:
  SKYTOPIA   the binary (default build/dev/bin/skytopia; copy it somewhere first if you will
             rebuild while a step runs)
  JOBS       runs at a time, one torch thread each (default 2: small models use two cores
             better as two one-thread runs than as one two-thread run)
  STEPS      training steps per run (default 1000). A larger value resumes finished runs up to
             it: the cosine schedule is recomputed for the new length, so the rate rises again
             at the step the run resumes from (the same for every run of a table)
  ABLATIONS  the configs of the ablations step (default: all six, the full model first)
  WINDOWS    windows of the probes step (default 2000)
  BASELINES  the configs of the baselines step (default: act nomad vint nwm navmorph bc; BC is
             last because its 1000-step run is bundled as assets/policy/bc.pt)

Evaluation: 20 OOD episodes x 3 goal modes (point, image, free) x 3 seeds.
EOF
}

B=${SKYTOPIA:-build/dev/bin/skytopia}
JOBS=${JOBS:-2}
STEPS=${STEPS:-1000}
OOD_SCENES="indoor-07 urban-13 urban-41 vegetation-09 vegetation-24"
ABLATIONS=${ABLATIONS:-skytopia skytopia_wo_fwd_inv skytopia_wo_inv skytopia_wo_fwd skytopia_pg skytopia_rh}
BASELINES=${BASELINES:-act nomad vint nwm navmorph bc}

scenes() {  # scenes FAMILY...: the train scenes of these families, comma-separated
  "$B" scene list | awk -v fams=" $* " '$3 == "train" && index(fams, " " $2 " ") { print $1 }' |
    paste -sd, -
}

step_data() {
  "$B" collect --per-scene 2 --scenes "$(scenes indoor urban)" --out data/train --threads 2
  "$B" collect --per-scene 1 --scenes "$(scenes vegetation)" --out data/train --threads 2
}

step_ood() {
  mkdir -p runs/ood
  for s in $OOD_SCENES; do
    [ -f "runs/ood/$s.json" ] ||
      "$B" episodes sample --scene "$s" --count 4 --seed 0 --out "runs/ood/$s.json"
  done
}

step_encoder() {
  [ -f runs/enc_flow/encoder.pt ] ||
    "$B" pretrain-encoder --data data/train --out runs/enc_flow/encoder.pt --steps 1200 --threads 2
}

# train_and_eval GROUP CONFIG AGENT [TRAIN_ARGS...]: one run, then its evaluation; logs beside it.
train_and_eval() {
  local group=$1 config=$2 agent=$3
  shift 3
  local run=runs/$group/$config eval=runs/$group/eval_${config}_s$STEPS
  [ -f "$eval/table.json" ] && return 0
  mkdir -p "runs/$group"
  "$B" train --config "policy/configs/$config.json" --data data/train --out "$run" \
    --steps "$STEPS" --threads 1 "$@" >> "runs/$group/train_$config.log" 2>&1
  "$B" eval --agent "$agent" --checkpoint "$run/deployed.pt" --episodes runs/ood/*.json \
    --modes point,image,free --seeds 0,1,2 --threads 1 --out "$eval" \
    > "$eval.log" 2>&1
  echo "$(date -u +%FT%TZ) $group/$config done: $eval/table.md"
}
export -f train_and_eval
export B STEPS

step_ablations() {
  test -f runs/enc_flow/encoder.pt || { echo "run the encoder step first" >&2; exit 2; }
  printf '%s\n' $ABLATIONS |
    xargs -P "$JOBS" -I{} bash -c 'train_and_eval ablations {} skytopia --encoder runs/enc_flow/encoder.pt'
}

step_baselines() {
  printf '%s\n' $BASELINES | xargs -P "$JOBS" -I{} bash -c 'train_and_eval baselines {} {}'
}

step_probes() {
  local c out
  for c in $ABLATIONS; do
    out=runs/ablations/probe_$c.md
    [ -f "runs/ablations/$c/checkpoint.pt" ] && [ ! -s "$out" ] || continue
    echo "$(date -u +%FT%TZ) probing runs/ablations/$c"
    "$B" probe --checkpoint "runs/ablations/$c/checkpoint.pt" --data data/train \
      --windows "${WINDOWS:-2000}" --splits 4 --depth --goals > "$out.part"
    mv "$out.part" "$out"  # only a finished probe counts as done
  done
  echo "| run | displacement (z^c) | depth (view tokens) | depth (pixels) | goal view − unrelated | goal vector − none |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: |"
  for c in $ABLATIONS; do
    out=runs/ablations/probe_$c.md
    [ -s "$out" ] || continue
    awk -F'|' -v run="$c" '
      { key = $2; gsub(/^ +| +$/, "", key) }
      key == "mean" { d = $3 } key == "backbone view tokens" { t = $3 }
      key == "the cell\47s pixels" { p = $3 }
      key ~ /^goal vector/ { gp = $3 } key ~ /^none/ { gn = $3 }
      key ~ /^the view 2 s ahead/ { gi = $3 } key ~ /^another flight/ { gu = $3 }
      END { printf "| %s |%s|%s|%s| %.3f | %.3f |\n", run, d, t, p, gi - gu, gp - gn }' "$out"
  done
}

step_tables() {
  local args=()
  for c in $ABLATIONS; do
    [ -f "runs/ablations/eval_${c}_s$STEPS/table.json" ] &&
      args+=("$c=runs/ablations/eval_${c}_s$STEPS:runs/ablations/$c")
  done
  [ ${#args[@]} -gt 0 ] && python3 scripts/ablation_table.py "${args[@]}"
  local dirs=()
  for c in $BASELINES; do
    [ -f "runs/baselines/eval_${c}_s$STEPS/table.json" ] && dirs+=("runs/baselines/eval_${c}_s$STEPS")
  done
  [ -f runs/eval_expert/table.json ] ||
    "$B" eval --agent expert --episodes runs/ood/*.json --modes point,image,free --seeds 0 \
      --out runs/eval_expert > runs/eval_expert.log 2>&1
  [ -f runs/eval_skytopia/table.json ] ||
    "$B" eval --agent skytopia --episodes runs/ood/*.json --modes point,image,free --seeds 0,1,2 \
      --out runs/eval_skytopia > runs/eval_skytopia.log 2>&1
  "$B" eval merge runs/eval_expert runs/eval_skytopia "${dirs[@]}"
}

[ $# -gt 0 ] || { usage; exit 2; }
for s in "$@"; do
  case $s in
    -h | --help) usage ;;
    data | ood | encoder | ablations | baselines | probes | tables) "step_$s" ;;
    *) echo "experiments.sh: unknown step '$s'" >&2; usage >&2; exit 2 ;;
  esac
done
