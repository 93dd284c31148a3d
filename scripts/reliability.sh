#!/usr/bin/env bash
# Regenerates every table of docs/reliability.md (issue 15), one after the other, and says how
# long each took: the bad-input table (about a minute), the fault-injection grid (resumable;
# hours on two cores: 13 rows x 4 worlds x 5 seeds of 150 s simulated flights) and the soak
# (19 missions back to back, about 10 simulated hours; under an hour alone on one core).
# Usage: scripts/reliability.sh [bad-inputs] [faults] [soak]   (default: all three)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
[ -x build/cli/vantage ] || bash scripts/build.sh
parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(bad-inputs faults soak)
for part in "${parts[@]}"; do
  start=$(date +%s)
  case "$part" in
    bad-inputs) python3 scripts/bad_input_table.py ;;
    faults)
      python3 scripts/fault_table.py run --work build/faults --jobs 2
      python3 scripts/fault_table.py table --work build/faults ;;
    soak) python3 scripts/soak.py --out build/soak --docs docs/reliability.md ;;
    *) echo "reliability.sh: unknown part '$part' (bad-inputs, faults, soak)" >&2; exit 2 ;;
  esac
  echo "reliability.sh: $part took $(( $(date +%s) - start )) s"
done
