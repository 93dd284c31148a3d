#!/usr/bin/env bash
# Builds Vantage and runs the whole test suite (unit and system tests) with CTest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
if [ "${CI:-}" = "true" ]; then export VANTAGE_WERROR=ON; fi
bash scripts/build.sh
bash scripts/install-node-deps.sh
cd build
ctest --output-on-failure -j "${VANTAGE_JOBS:-$(nproc)}" "$@"
