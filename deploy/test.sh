#!/usr/bin/env bash
# README command 2: set up (packages, build) and run the whole test suite with ctest.
# Extra arguments are CMake options for the build, e.g. -DSWATCHD_WERROR=ON (what CI passes).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/deploy/build.sh" -DSWATCHD_BUILD_TESTS=ON "$@"
cd "$root/build"
ctest --output-on-failure -j2 --timeout 900
