#!/usr/bin/env bash
# Builds Vantage and runs the whole test suite (unit and system tests) with CTest, then the unit
# tests again under ASan and UBSan and the readers' fuzz harnesses, in one instrumented build.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
if [ "${CI:-}" = "true" ]; then export VANTAGE_WERROR=ON; fi
bash scripts/build.sh
bash scripts/install-node-deps.sh
(cd build && ctest --output-on-failure -j "${VANTAGE_JOBS:-$(nproc)}" "$@")
# The unit tests under ASan and UBSan (docs/reliability.md): clang-14 in build-fuzz/, less the
# slowest and the compiler-dependent ones (scripts/sanitize.sh says which).
# VANTAGE_SANITIZE_TESTS=0 skips them.
if [ "${VANTAGE_SANITIZE_TESTS:-1}" != "0" ]; then
  bash scripts/sanitize.sh
fi
# The readers' fuzz harnesses, briefly (docs/reliability.md), in the same instrumented build:
# 15 s each on the seed corpus, then the kept crashers. VANTAGE_FUZZ_SECONDS=0 skips them.
if [ "${VANTAGE_FUZZ_SECONDS:-15}" != "0" ]; then
  bash scripts/fuzz.sh --time "${VANTAGE_FUZZ_SECONDS:-15}"
fi
