#!/usr/bin/env bash
# Checks that every tracked C++ file is formatted as the root .clang-format says (CI runs this).
# Prints the offending lines and exits non-zero; fix them with `clang-format-14 -i FILE...`.
# Usage: deploy/check-format.sh [FILE...]   (default: every tracked .cpp/.hpp/.h/.cc file)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
command -v clang-format-14 >/dev/null || bash deploy/install-deps.sh --lint
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
fi
clang-format-14 --dry-run --Werror "${files[@]}"
echo "check-format: ${#files[@]} files formatted as .clang-format says"
