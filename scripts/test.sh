#!/usr/bin/env bash
# Builds Vantage and runs the whole test suite (unit and system tests) with CTest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
if [ "${CI:-}" = "true" ]; then export VANTAGE_WERROR=ON; fi
bash scripts/build.sh
bash scripts/install-node-deps.sh
(cd build && ctest --output-on-failure -j "${VANTAGE_JOBS:-$(nproc)}" "$@")
# The readers' fuzz harnesses, briefly (docs/reliability.md): clang-14 with ASan and UBSan,
# 15 s each on the seed corpus, then the kept crashers. VANTAGE_FUZZ_SECONDS=0 skips them.
if [ "${VANTAGE_FUZZ_SECONDS:-15}" != "0" ]; then
  bash scripts/fuzz.sh --time "${VANTAGE_FUZZ_SECONDS:-15}"
fi
