#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz, clang-14 with ASan and UBSan) in build-fuzz/ (the
# instrumented build of scripts/configure-instrumented.sh, shared with scripts/sanitize.sh) and
# runs each on its seed corpus, then on the kept crashers (tests/fuzz/regressions/<name>/).
# Usage: scripts/fuzz.sh [--time SECONDS | --runs N] [harness...]
#   --time S   fuzz each harness for S seconds (default 20, what CI runs)
#   --runs N   fuzz each harness for N executions instead (docs/reliability.md used 10^6)
# Prints one line per harness (executions, new corpus entries, peak RSS) and exits non-zero
# when any harness found a crash, a leak, a sanitizer report or an out-of-memory; the input
# that did it is left in build-fuzz/crashes/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
limit=(-max_total_time=20)
harnesses=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) limit=(-max_total_time="$2"); shift 2 ;;
    --runs) limit=(-runs="$2"); shift 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
jobs="${VANTAGE_JOBS:-$(nproc)}"
# The instrumented build that scripts/sanitize.sh runs the unit tests in.
bash scripts/configure-instrumented.sh
cmake --build build-fuzz --target vantage_fuzzers -j "$jobs"
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(map_ply map_pcd map_obj map_stl map_off map_xyz map_bt mission_json scenario_json
             options_json tsplib mavlink sensor_channel)
fi
corpus_of() {
  case "$1" in
    map_*) echo "${1#map_}" ;;
    *_json) echo "${1%_json}" ;;
    *) echo "$1" ;;
  esac
}
mkdir -p build-fuzz/crashes
failed=0
printf "%-16s %12s %8s %10s %s\n" harness executions corpus peak_rss result
for h in "${harnesses[@]}"; do
  bin="build-fuzz/tests/fuzz/fuzz_$h"
  seeds="tests/fuzz/corpus/$(corpus_of "$h")"
  work="build-fuzz/corpus/$h"
  mkdir -p "$work"
  log="build-fuzz/fuzz_$h.log"
  result=ok
  # -malloc_limit_mb: no single allocation may ask for more (a count read from the input);
  # -rss_limit_mb: nor may the process grow beyond it. Leak checking is on (ASan's default).
  if ! "$bin" "${limit[@]}" -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
      -artifact_prefix="build-fuzz/crashes/$h-" "$work" "$seeds" >"$log" 2>&1; then
    result="FAILED (see $log)"
    failed=1
  fi
  regressions="tests/fuzz/regressions/$(corpus_of "$h")"
  if [ "$result" = ok ] && [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    if ! "$bin" -rss_limit_mb=2048 -malloc_limit_mb=1024 "$regressions"/* \
        >"build-fuzz/fuzz_${h}_regressions.log" 2>&1; then
      result="FAILED on a kept crasher (see build-fuzz/fuzz_${h}_regressions.log)"
      failed=1
    fi
  fi
  execs=$(awk '/stat::number_of_executed_units/{print $2}' "$log" | tail -1)
  rss=$(awk '/stat::peak_rss_mb/{print $2}' "$log" | tail -1)
  entries=$(find "$work" -type f | wc -l)
  printf "%-16s %12s %8s %7s MB %s\n" "$h" "${execs:-?}" "$entries" "${rss:-?}" "$result"
done
exit $failed
