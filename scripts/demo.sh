#!/usr/bin/env bash
# The demo: builds Vantage (installing what it needs), plans a bundled sample and prints the
# mission summary. Output goes to demo-output/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/build.sh
out=demo-output
mkdir -p "$out"
sample=office_floor
echo
echo "== vantage plan samples/$sample.ply"
build/cli/vantage plan "samples/$sample.ply" --config "samples/configs/$sample.json" \
  -o "$out/$sample.mission.json"
echo
echo "Mission written to $out/$sample.mission.json (format: docs/mission-format.md)."
