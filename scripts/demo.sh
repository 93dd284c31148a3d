#!/usr/bin/env bash
# The demo: builds Vantage (installing what it needs), plans a bundled sample, flies the mission
# in a simulated world with unforeseen boxes and walking people, prints the coverage and writes
# pictures. Everything goes to demo-output/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/build.sh
out=demo-output
rm -rf "$out"
mkdir -p "$out"
sample=office_floor
echo
echo "== 1/3 plan: samples/$sample.ply"
build/cli/vantage plan "samples/$sample.ply" --config "samples/configs/$sample.json" -q \
  -o "$out/$sample.mission.json"
build/cli/vantage render "$out/$sample.mission.json" --map "samples/$sample.ply" \
  -o "$out/$sample.mission.png"
echo
echo "== 2/3 simulate: samples/scenarios/${sample}_people.json (3 boxes and 2 people the map does not show)"
build/cli/vantage sim "$out/$sample.mission.json" --scenario "samples/scenarios/${sample}_people.json" \
  -o "$out/sim"
echo
echo "== 3/3 results"
grep -E '"(coverage|collisions|min_clearance_m|flight_time_s|viewpoints_visited|viewpoints_skipped)"' \
  "$out/sim/report.json" | sed 's/^ */  /'
echo
echo "Pictures: $out/$sample.mission.png (the plan), $out/sim/top_down.png and .svg (flown path,"
echo "obstacles, coverage heat map), $out/sim/coverage.ply (covered and uncovered samples)."
