#!/usr/bin/env bash
# Configures the instrumented build in build-fuzz/: clang-14, every target of ours built with
# ASan and UBSan (VANTAGE_SANITIZE=address,undefined) and libFuzzer's coverage
# instrumentation (VANTAGE_FUZZ=ON), RelWithDebInfo, tests included. scripts/sanitize.sh (the
# unit tests) and scripts/fuzz.sh (the harnesses) both build in it, so the libraries are
# instrumented and compiled once (docs/reliability.md).
# Usage: scripts/configure-instrumented.sh (VANTAGE_WERROR=ON as in scripts/build.sh)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/install-deps.sh clang-14 libclang-rt-14-dev
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVANTAGE_FUZZ=ON -DVANTAGE_SANITIZE=address,undefined -DVANTAGE_BUILD_TESTS=ON \
  -DVANTAGE_WERROR="${VANTAGE_WERROR:-OFF}" \
  >build-fuzz-configure.log 2>&1 || { cat build-fuzz-configure.log; exit 1; }
