#!/usr/bin/env bash
# Evaluation speed-up with DDS workers: the same evaluation flown by `skytopia eval` alone, then
# spread over 1, 2 and 4 `skytopia worker` processes on this machine. Prints each wall time, the
# speed-up against the local run, and whether every per-episode result equals the local one.
#
#   bench/bench_eval_workers.sh [BIN] [AGENT] [EPISODES_PER_SCENE]
#   bench/bench_eval_workers.sh build/bin/skytopia expert 4
set -euo pipefail
bin=$(realpath "${1:-build/bin/skytopia}")
agent=${2:-expert}
count=${3:-4}
domain=${SKYTOPIA_BENCH_DOMAIN:-91}
work=$(mktemp -d)
trap 'pkill -P $$ 2>/dev/null || true; rm -rf "$work"' EXIT

# Episodes on two OOD scenes, so that each worker loads scenes as a remote machine would.
for s in indoor-07 urban-13; do
  "$bin" episodes sample --scene "$s" --count "$count" --seed 0 --out "$work/$s.json" > /dev/null
done
episodes="$work/indoor-07.json,$work/urban-13.json"
args=(eval --agent "$agent" --episodes "$episodes" --modes point,image,free --seeds 0,1
      --threads 1)

seconds() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > /dev/null 2>&1
  t1=$(date +%s.%N)
  awk "BEGIN { print $t1 - $t0 }"
}

local_s=$(seconds "$bin" "${args[@]}" --out "$work/local")
runs=$(find "$work/local/episodes" -name '*.json' | wc -l)
echo "machine: $(nproc) cores; $runs runs of $agent ($count episodes x 2 scenes x 3 modes x 2 seeds)"
printf '%-10s %8s %9s %s\n' run seconds speed-up same-results
printf '%-10s %8.2f %9s %s\n' local "$local_s" 1.00 -
for n in 1 2 4; do
  pids=()
  for i in $(seq 1 "$n"); do
    "$bin" worker --name "bench$i" --domain "$domain" > "$work/worker$i.log" 2>&1 &
    pids+=($!)
  done
  sleep 1
  s=$(seconds "$bin" "${args[@]}" --out "$work/w$n" --workers dds --domain "$domain")
  kill "${pids[@]}" 2> /dev/null || true
  wait "${pids[@]}" 2> /dev/null || true
  same=yes
  diff -rq "$work/local/episodes" "$work/w$n/episodes" > /dev/null || same=no
  printf '%-10s %8.2f %9.2f %s\n' "$n worker$([ "$n" = 1 ] || echo s)" "$s" \
    "$(awk "BEGIN { print $local_s / $s }")" "$same"
done
