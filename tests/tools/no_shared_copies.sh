#!/usr/bin/env bash
# Checks that no file of the repository is a byte copy of a third-party test input under
# ../shared/assets (the project reads those in tests, never copies them). A ctest runs this.
#
#   tests/tools/no_shared_copies.sh [SHARED_DIR]   default: ../shared beside the checkout
#
# Compares SHA-256 digests of the files git tracks (or, outside a git checkout, every file under
# the source tree but build directories) with those of every file under SHARED_DIR/assets.
# Without that directory it says so and exits 0: there is nothing to compare against.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
shared=${1:-$root/../shared}
if [[ ! -d $shared/assets ]]; then
  echo "no_shared_copies: $shared/assets is absent; nothing to compare against"
  exit 0
fi
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  list_ours() { git ls-files -z; }
else
  list_ours() { find . -path './build*' -prune -o -type f -print0; }
fi
declare -A theirs
while IFS= read -r -d '' f; do
  [[ -s $f ]] || continue  # an empty file is everyone's
  theirs[$(sha256sum "$f" | cut -d' ' -f1)]=${f#"$shared/"}
done < <(find "$shared/assets" -type f -print0)
copies=0
while IFS= read -r -d '' f; do
  [[ -f $f && -s $f ]] || continue
  digest=$(sha256sum "$f" | cut -d' ' -f1)
  if [[ -n ${theirs[$digest]:-} ]]; then
    echo "no_shared_copies: $f is a byte copy of ../shared/${theirs[$digest]}" >&2
    copies=$((copies + 1))
  fi
done < <(list_ours)
if ((copies > 0)); then
  echo "no_shared_copies: $copies file(s) copied from ../shared/assets; generate fixtures instead" >&2
  exit 1
fi
echo "no_shared_copies: no tracked file equals any of ${#theirs[@]} shared assets"
