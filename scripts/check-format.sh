#!/usr/bin/env bash
# Checks that the C++ files changed since a base commit are formatted as .clang-format says
# (clang-format 14, `--dry-run -Werror`): prints what clang-format would change and exits 1
# when a file is not formatted, 0 otherwise. Files outside git (build trees, node_modules)
# and deleted files are not checked.
# Usage: scripts/check-format.sh [BASE]
# BASE, when not given:
#   - the merge base of HEAD with origin/main, when origin/main exists and HEAD is not on it:
#     what the branch changes;
#   - otherwise HEAD~1: what the last commit changes (CI on main itself, or a clone without
#     origin/main);
#   - with neither (a clone holding a single commit, or a shallow clone of depth 1), nothing
#     is checked and it says so: there is no base to tell a changed file from an old one.
# Uncommitted changes count as changes (the diff is from BASE to the working tree), and so do
# new files git does not know yet (untracked, not ignored).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

clang_format="${CLANG_FORMAT:-}"
if [ -z "$clang_format" ]; then
  if ! command -v clang-format-14 >/dev/null 2>&1; then
    bash scripts/install-deps.sh clang-format-14
  fi
  clang_format=clang-format-14
fi

base="${1:-}"
if [ -z "$base" ]; then
  if git rev-parse -q --verify origin/main >/dev/null; then
    merge_base="$(git merge-base HEAD origin/main || true)"
    if [ -n "$merge_base" ] && [ "$merge_base" != "$(git rev-parse HEAD)" ]; then
      base="$merge_base"
    fi
  fi
  if [ -z "$base" ] && git rev-parse -q --verify 'HEAD~1^{commit}' >/dev/null; then
    base="HEAD~1"
  fi
  if [ -z "$base" ]; then
    echo "check-format: no base to compare with (no branch point with origin/main, and HEAD~1 is not in this clone): nothing checked"
    exit 0
  fi
fi

files=()
while IFS= read -r -d '' f; do
  files+=("$f")
done < <(git diff -z --name-only --diff-filter=d "$base" -- '*.cc' '*.h' '*.cpp' '*.hpp'
         git ls-files -z --others --exclude-standard -- '*.cc' '*.h' '*.cpp' '*.hpp')

if [ ${#files[@]} -eq 0 ]; then
  echo "check-format: no C++ file changed since $(git rev-parse --short "$base")"
  exit 0
fi
if "$clang_format" --dry-run -Werror "${files[@]}"; then
  echo "check-format: ${#files[@]} C++ file(s) changed since $(git rev-parse --short "$base"), all formatted"
else
  echo "check-format: not formatted as .clang-format says (above); fix with: $clang_format -i FILE" >&2
  exit 1
fi
