#!/usr/bin/env bash
# The upload page in a real browser: installs Debian's chromium (deploy/install-deps.sh --browser)
# and playwright-core (npm ci, from package-lock.json; playwright downloads no browser of its own),
# then runs upload_page.test.mjs with node's test runner against build/swatchd (built first when
# it is missing; SWATCHD_BIN names another binary).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/deploy/install-deps.sh" --browser
export SWATCHD_BIN="${SWATCHD_BIN:-$root/build/swatchd}"
if [ ! -x "$SWATCHD_BIN" ]; then
  bash "$root/deploy/build.sh"
fi
cd "$root/tests/browser"
PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error
node --test --test-concurrency=1 --test-reporter=spec upload_page.test.mjs
