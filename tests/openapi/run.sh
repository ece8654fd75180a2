#!/usr/bin/env bash
# CI: lints api/openapi.yaml with the pinned @redocly/cli of package-lock.json (its recommended
# rules, redocly.yaml); fails on any error. Node.js and npm come from deploy/install-deps.sh
# --manifests when missing. The parser/spec agreement is tests/api/openapi_test.cpp.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/deploy/install-deps.sh" --manifests
cd "$root/tests/openapi"
npm ci --no-audit --no-fund --loglevel=error
REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true \
  npx --no-install redocly lint --config redocly.yaml --format=stylish "$root/api/openapi.yaml"
