#!/usr/bin/env bash
# Installs the Debian 12 packages Vantage builds against, skipping those already present.
# Idempotent: runs `apt-get update` only when something must be installed.
# Usage: scripts/install-deps.sh [extra packages...] (scripts/fuzz.sh adds clang-14 and
# libclang-rt-14-dev).
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libpcl-dev
  libcgal-dev
  liboctomap-dev
  libdynamicedt3d-dev
  libceres-dev
  libcli11-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libembree-dev libtbb-dev
  libpng-dev
  nodejs
  python3
)
packages+=("$@")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm runs the schema tests' validator (scripts/install-node-deps.sh). Debian ships it as its
# own package; some nodejs builds (NodeSource) bundle it and conflict with that package.
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
