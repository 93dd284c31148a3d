#!/usr/bin/env bash
# Installs the npm packages the tests use (tests/schema: ajv-cli, the independent JSON Schema
# validator for docs/*.schema.json), exactly as pinned in tests/schema/package-lock.json.
# Idempotent: skips `npm ci` when the installed tree matches the lockfile. Needs node and npm
# (Debian packages nodejs and npm, see scripts/install-deps.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$here/tests/schema"
if ! command -v npm >/dev/null 2>&1; then
  echo "install-node-deps: npm not found; install the Debian packages nodejs and npm" >&2
  exit 1
fi
stamp="$dir/node_modules/.package-lock.json"
# npm writes node_modules/.package-lock.json on every install: newer than the lockfile means
# the tree was installed from this lockfile.
if [ -x "$dir/node_modules/.bin/ajv" ] && [ "$stamp" -nt "$dir/package-lock.json" ]; then
  echo "install-node-deps: tests/schema/node_modules is up to date"
  exit 0
fi
echo "install-node-deps: npm ci in tests/schema"
(cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
