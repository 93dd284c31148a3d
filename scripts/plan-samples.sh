#!/usr/bin/env bash
# Plans every bundled sample with its config into samples/missions/ (mission + reference
# OctoMap). The output is deterministic, so a diff after a planner change shows its effect.
# Usage: scripts/plan-samples.sh [build-dir]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
mkdir -p "$here/samples/missions"
for cfg in "$here"/samples/configs/*.json; do
  name="$(basename "$cfg" .json)"
  "$build/cli/vantage" plan "$here/samples/$name.ply" --config "$cfg" -q \
    -o "$here/samples/missions/$name.mission.json"
done
