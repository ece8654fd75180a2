#!/usr/bin/env bash
# CI: validates deploy/k8s offline (no cluster) with the pinned npm packages of package-lock.json
# (kubernetes-models, kubernetes-types + typescript, yaml), then runs manifests.test.mjs with
# node's test runner. Node.js and npm come from deploy/install-deps.sh --manifests when missing.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/deploy/install-deps.sh" --manifests
cd "$root/tests/manifests"
npm ci --no-audit --no-fund --loglevel=error
node --test --test-reporter=spec manifests.test.mjs
