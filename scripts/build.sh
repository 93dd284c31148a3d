#!/usr/bin/env bash
# Installs missing Debian packages, then configures and builds Vantage (Release) in build/.
# Usage: scripts/build.sh [extra cmake args...]
# Set VANTAGE_WERROR=ON to treat warnings as errors (CI does).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/install-deps.sh
jobs="${VANTAGE_JOBS:-$(nproc)}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
  -DVANTAGE_WERROR="${VANTAGE_WERROR:-OFF}" "$@" >build-configure.log 2>&1 || {
  cat build-configure.log; exit 1; }
cmake --build build -j "$jobs"
