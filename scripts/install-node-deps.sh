#!/usr/bin/env bash
# Installs the npm packages the tests use, each exactly as pinned in its package-lock.json:
#   tests/schema: ajv-cli, the independent JSON Schema validator for docs/*.schema.json;
#   tests/peer: node-mavlink, the independent MAVLink v2 peer of formats/mavlink.h.
# Idempotent: skips `npm ci` in a directory whose installed tree matches its lockfile. Needs node
# and npm (Debian packages nodejs and npm, see scripts/install-deps.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if ! command -v npm >/dev/null 2>&1; then
  echo "install-node-deps: npm not found; install the Debian packages nodejs and npm" >&2
  exit 1
fi
# install <directory under tests/> <a file that npm ci installs there>
install() {
  local dir="$here/tests/$1"
  local stamp="$dir/node_modules/.package-lock.json"
  # npm writes node_modules/.package-lock.json on every install: newer than the lockfile means
  # the tree was installed from this lockfile.
  if [ -e "$dir/node_modules/$2" ] && [ "$stamp" -nt "$dir/package-lock.json" ]; then
    echo "install-node-deps: tests/$1/node_modules is up to date"
    return
  fi
  echo "install-node-deps: npm ci in tests/$1"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
}
install schema .bin/ajv
install peer node-mavlink/package.json
