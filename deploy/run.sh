#!/usr/bin/env bash
# README command 1: set up (packages, build) and start swatchd on 127.0.0.1:8080.
# Extra arguments go to `swatchd serve` (e.g. --port 9000, --env-dir DIR); see `swatchd serve --help`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/deploy/build.sh"
export MESA_SHADER_CACHE_DISABLE=true   # no shader cache in $HOME (docs/threats.md, T14)
exec "$root/build/swatchd" serve "$@"
