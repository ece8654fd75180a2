#!/usr/bin/env bash
# Runs clang-tidy-14 with the checks of the root .clang-tidy over C++ sources, using the compile
# commands of build/ (configured here if it has none). Any finding fails the run.
# Usage: deploy/lint.sh [FILE...]   (default: every tracked .cpp file)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
command -v clang-tidy-14 >/dev/null || bash deploy/install-deps.sh --lint

if [ ! -f build/compile_commands.json ]; then
  bash deploy/install-deps.sh
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSWATCHD_BUILD_TESTS=ON \
        -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
fi
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files '*.cpp')
fi
printf '%s\0' "${files[@]}" |
  xargs -0 -n 1 -P "$(nproc)" clang-tidy-14 -p build --quiet \
    --extra-arg=-Wno-unknown-warning-option  # GCC-only flags of the build (-Wno-restrict)
echo "lint: ${#files[@]} files pass the checks of .clang-tidy"
