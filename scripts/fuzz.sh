#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan) and fuzzes each parser of tests/fuzz for
# a while, from its seed corpus. Prints, per target, the executions, executions per second and the
# coverage reached (edges, and libFuzzer's features), and exits 1 when a target found a crash, a
# leak, undefined behaviour, a timeout or an allocation over the limit.
# Usage: bash scripts/fuzz.sh [--seconds N] [--smoke] [TARGET...]
#   --seconds N   per target (default 600: the campaign); --smoke is --seconds 20
#   TARGET...     some of: gaussian_ply splat mesh_obj mesh_ply scene_json episodes demonstrations
#                 ws_request http_target dds_messages checkpoint_meta (default: all)
# The corpus a run grows is kept in build/fuzz/corpus/<target>/ (the seeds in tests/fuzz/corpus/
# are not touched), so a second run goes on where the first stopped. What a target found is
# written to build/fuzz/findings/<target>/; copy it into tests/fuzz/corpus/<target>/ as
# crash-<what> once it is fixed, and the replay test keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=600
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --smoke) seconds=20; shift ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if [ ${#targets[@]} -eq 0 ]; then
  for f in tests/fuzz/corpus/*/; do targets+=("$(basename "$f")"); done
fi
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/corpus/$t" ] || { echo "fuzz.sh: no fuzz target '$t' (see --help)" >&2; exit 2; }
done

cmake --preset fuzz > /dev/null
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"

failed=0
printf '%-16s %10s %10s %8s %8s  %s\n' target runs 'exec/s' edges features result
for t in "${targets[@]}"; do
  corpus="build/fuzz/corpus/$t" findings="build/fuzz/findings/$t" log="build/fuzz/$t.log"
  mkdir -p "$corpus" "$findings"
  status=0
  ASAN_OPTIONS=detect_leaks=1 "build/fuzz/bin/fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$findings/" > "$log" 2>&1 || status=$?
  runs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
  rate=$(grep -oE 'stat::average_exec_per_sec: +[0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  result=ok
  if [ "$status" -ne 0 ]; then
    result="FOUND: $(grep -m1 -E 'ERROR: |runtime error|Test unit written' "$log" || echo "exit $status") ($log)"
    failed=1
  fi
  printf '%-16s %10s %10s %8s %8s  %s\n' "$t" "${runs:-0}" "${rate:-0}" "${cov:-0}" "${ft:-0}" "$result"
done
exit $failed
