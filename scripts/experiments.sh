#!/usr/bin/env bash
# Regenerates docs/results.md: the experiments of issue 5 on the shared scenarios.
#
# For each scenario (default: floorplan1_dynamic_6, floorplan2_dynamic_5,
# tunnel_straight_dynamic_5 from ../shared/scenarios, and the bundled office_floor_people,
# tunnel_bend_people and column_hall_people from samples/scenarios) the map is planned twice with
# its config (samples/shared_maps/ or samples/configs/) and the scenario's start (`--preset default` and
# `--preset paper-baseline`), and flown in three settings:
#   static  - the scenario without its obstacles (the reference world),
#   boxes   - with its unforeseen static boxes,
#   people  - with its boxes and walking people (the scenario as given),
# by four variants: Vantage as designed, --no-view-adapt, --no-dynamic-avoidance, and the
# paper-baseline mission flown as designed. Every run uses the same seed.
#
# Usage: scripts/experiments.sh [build-dir] [work-dir]
# Environment: SEED (default 1), SCENARIOS (space-separated names), MAX_TIME (seconds of
# simulated time per run, default 0 = from the mission), SETTINGS, VARIANTS (subsets),
# RESULTS (the table to write, default docs/results.md), BUILD_NOTE (a line for its header
# naming the build that flew the cells, e.g. "Build: de305da.").
# A run that fails or was not run is listed as missing in the table; nothing is made up.
# Cells that already have a report in the work dir are not run again (RERUN=1 forces it;
# TABLE_ONLY=1 only rebuilds the table from the work dir). JOBS=N (default 1) flies N cells at
# a time: Vantage as designed first, then the ablations, then the paper-baseline missions, so
# that a run stopped early has the most important cells (the whole grid takes about 3 hours
# with JOBS=2 on a 2-core machine; see docs/simulator.md).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
work="${2:-${TMPDIR:-/tmp}/vantage-experiments}"
shared="${VANTAGE_SHARED_DIR:-$here/../shared}"
seed="${SEED:-1}"
max_time="${MAX_TIME:-0}"
scenarios="${SCENARIOS:-floorplan1_dynamic_6 floorplan2_dynamic_5 tunnel_straight_dynamic_5 office_floor_people tunnel_bend_people column_hall_people}"
settings="${SETTINGS:-static boxes people}"
variants="${VARIANTS:-vantage no-view-adapt no-dynamic-avoidance paper-baseline}"
vantage="$build/cli/vantage"
results="${RESULTS:-$here/docs/results.md}"
command -v jq > /dev/null || { echo "experiments.sh: jq is required" >&2; exit 2; }
[ -x "$vantage" ] || { echo "experiments.sh: $vantage not built" >&2; exit 2; }
mkdir -p "$work"

if [ "${JOBS:-1}" -gt 1 ] && [ -z "${TABLE_ONLY:-}" ] && [ -z "${EXPERIMENTS_CHILD:-}" ]; then
  self="${BASH_SOURCE[0]}"
  # Plan every mission first (a cell list of no settings), then fly the cells in parallel.
  for name in $scenarios; do
    EXPERIMENTS_CHILD=1 SCENARIOS="$name" SETTINGS=" " bash "$self" "$build" "$work"
  done
  for variant in vantage no-dynamic-avoidance no-view-adapt paper-baseline; do
    case " $variants " in *" $variant "*) ;; *) continue ;; esac
    for name in $scenarios; do
      for setting in $settings; do
        [ "$variant" = no-dynamic-avoidance ] && [ "$setting" != people ] && continue
        echo "$name $setting $variant"
      done
    done
  done | xargs -P "$JOBS" -L1 bash -c 'EXPERIMENTS_CHILD=1 SCENARIOS=$0 SETTINGS=$1 VARIANTS=$2 \
    bash "'"$self"'" "'"$build"'" "'"$work"'"'
  TABLE_ONLY=1 exec bash "$self" "$build" "$work"
fi

# One line of the table for a finished, failed or missing run.
row() {
  local name="$1" setting="$2" variant="$3" out="$4"
  if [ -f "$out/report.json" ]; then
    jq -r --arg n "$name" --arg s "$setting" --arg v "$variant" \
      '"| \($n) | \($s) | \($v) | \(.seed) | \(.coverage) | \(.collisions) | \(.min_clearance_m) | \(.flight_time_s) | \(.path_length_m) | \(.mean_abs_yaw_change_rad) | \(.viewpoints_visited) | \(.viewpoints_blocked) | \(.viewpoints_skipped) | \(.coverage_excluded_samples) | \(.zbuffer_coverage) | \(.give_ways // 0) | \(.real_time_factor) |"' \
      "$out/report.json"
  elif [ -f "$out.txt" ] && grep -q "error" "$out.txt"; then
    echo "| $name | $setting | $variant | $seed | missing: run failed ($(grep -m1 error "$out.txt" | tr '|' '/')) | | | | | | | | | | | | |"
  elif [ -f "$out.txt" ]; then
    echo "| $name | $setting | $variant | $seed | missing: not finished (stopped at the deadline) | | | | | | | | | | | | |"
  else
    echo "| $name | $setting | $variant | $seed | missing: not run | | | | | | | | | | | | |"
  fi
}

# Runs every cell that has no result yet (TABLE_ONLY=1 only rebuilds the table; RERUN=1 runs
# every cell again).
rows=()
for name in $scenarios; do
  # Shared scenarios first, then the bundled ones in samples/scenarios/.
  scenario="$shared/scenarios/$name.json"
  [ -f "$scenario" ] || scenario="$here/samples/scenarios/$name.json"
  if [ ! -f "$scenario" ]; then
    echo "experiments.sh: scenario $name not found in $shared/scenarios or samples/scenarios, skipped" >&2
    continue
  fi
  map_rel="$(jq -r .reference_map "$scenario")"
  map="$(cd "$(dirname "$scenario")" && realpath "$map_rel")"
  map_name="$(basename "$map" | sed 's/\.[^.]*$//')"
  read -r sx sy sz < <(jq -r '.start | map(tostring) | join(" ")' "$scenario")
  dir="$work/$name"
  mkdir -p "$dir"
  for preset in default paper-baseline; do
    if [ ! -f "$dir/$preset.mission.json" ] && [ -z "${TABLE_ONLY:-}" ]; then
      echo "== plan $map_name ($preset)" >&2
      config="$here/samples/shared_maps/$map_name.json"
      [ -f "$config" ] || config="$here/samples/configs/$map_name.json"
      "$vantage" plan "$map" --config "$config" \
        --preset "$preset" --start "$sx" "$sy" "$sz" -q -o "$dir/$preset.mission.json" \
        > "$dir/$preset.plan.txt" || echo "experiments.sh: planning $name ($preset) failed" >&2
    fi
  done
  # The three worlds, with the map path made absolute (written once, so that parallel
  # invocations never read a half-written file).
  world() {
    [ -f "$dir/$1.scenario.json" ] && return
    jq --arg m "$map" ".reference_map = \$m | $2" "$scenario" > "$dir/$1.scenario.json.tmp" &&
      mv "$dir/$1.scenario.json.tmp" "$dir/$1.scenario.json"
  }
  world static '.static_obstacles = [] | .dynamic_obstacles = []'
  world boxes '.dynamic_obstacles = []'
  world people '.'
  for setting in $settings; do
    for variant in $variants; do
      if [ "$variant" = no-dynamic-avoidance ] && [ "$setting" != people ]; then
        # Without moving obstacles there is no track to withhold: the run equals "vantage".
        rows+=("| $name | $setting | $variant | $seed | same as vantage (no moving obstacles, so no tracks to withhold; not flown) | | | | | | | | | | | | |")
        continue
      fi
      mission="$dir/default.mission.json"
      flags=""
      case "$variant" in
        no-view-adapt) flags="--no-view-adapt" ;;
        no-dynamic-avoidance) flags="--no-dynamic-avoidance" ;;
        paper-baseline) mission="$dir/paper-baseline.mission.json" ;;
      esac
      out="$dir/$setting.$variant"
      if [ -z "${TABLE_ONLY:-}" ] && { [ -n "${RERUN:-}" ] || [ ! -f "$out/report.json" ]; }; then
        echo "== sim $name $setting $variant" >&2
        "$vantage" sim "$mission" --scenario "$dir/$setting.scenario.json" -o "$out" \
          --seed "$seed" --max-time "$max_time" -q $flags > "$out.txt" 2>&1
      fi
      rows+=("$(row "$name" "$setting" "$variant" "$out")")
    done
  done
done

[ -n "${EXPERIMENTS_CHILD:-}" ] && exit 0  # A cell of a JOBS run: the parent writes the table.
{
  echo "# Results: \`vantage sim\` on the shared and bundled scenarios"
  echo
  echo "Generated by \`scripts/experiments.sh\` (do not edit by hand; see docs/simulator.md for"
  echo "what the simulator models). Missions are planned with \`samples/shared_maps/<map>.json\`"
  echo "(shared maps) or \`samples/configs/<map>.json\` (bundled samples)"
  echo "and the scenario's start; *static* is the scenario without obstacles, *boxes* adds its"
  echo "unforeseen static boxes, *people* is the scenario as given (boxes and walking people)."
  echo "*paper-baseline* is the mission of \`vantage plan --preset paper-baseline\` flown as designed."
  echo "Simulated time limit per run: ${max_time} s (0 = from the mission). The grid is"
  echo "scenarios \`${scenarios}\` x settings \`${settings}\` x variants \`${variants}\`;"
  echo "cells marked *missing* were not run (out of time) or failed. Machine: $(nproc) cores,"
  echo "$(uname -m), shared with other builds, so the real-time factors are load-dependent."
  [ -n "${BUILD_NOTE:-}" ] && echo "$BUILD_NOTE"
  echo "Which builds made the cells, and the cells re-run after later fixes: \"How the grid got"
  echo "here\" below."
  echo
  echo "| scenario | setting | variant | seed | coverage | collisions | min clearance [m] | flight time [s] | path [m] | mean abs dyaw [rad] | visited | blocked | skipped | excluded samples | z-buffer coverage | give ways | real-time factor |"
  echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
  for r in "${rows[@]}"; do echo "$r"; done
  # Everything of the old file after the generated table is kept: the sections written by
  # hand (each from its first "## " heading on) and the Monte-Carlo section
  # (scripts/montecarlo.py table --section).
  if [ -f "$results" ] && grep -q '^## \|^<!-- montecarlo:begin' "$results"; then
    echo
    awk 'found || /^## / || /^<!-- montecarlo:begin/ { found = 1; print }' "$results"
  fi
} > "$results.tmp"
mv "$results.tmp" "$results"
echo "wrote $results" >&2
