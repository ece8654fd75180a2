#!/usr/bin/env bash
# CI job: every fuzz target briefly (SWATCHD_FUZZ_CI_SECONDS, default 30 s each, under nice), in
# the clang fuzz build (tests/fuzz/run.sh), plus the corpus and regression replay by the fuzz
# binaries themselves (-runs=0: each file once, with ASan + UBSan). The targets fuzz in two
# lanes side by side (SWATCHD_FUZZ_LANES=2: a fuzzer uses one core), each still for its seconds.
# Runs are not recorded in tests/fuzz/runs.tsv. Fails on any crash, hang, OOM or sanitizer
# report. The plain-build replay (ctest fuzz_replay.*) runs with the normal test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
seconds=${SWATCHD_FUZZ_CI_SECONDS:-30}
build=${SWATCHD_FUZZ_BUILD:-$root/build-fuzz}
start=$SECONDS
bash "$root/deploy/install-deps.sh" --fuzz
SWATCHD_FUZZ_BUILD=$build bash "$root/tests/fuzz/run.sh" build
echo "fuzz ci: build $((SECONDS - start)) s"
status=0
# The targets that reach OpenImageIO need the slow unwinder for their leak suppression
# (tests/sanitizers/lsan.supp).
unwind_option() { case $1 in texture | environment) echo ":fast_unwind_on_malloc=0" ;; esac; }
for t in gltf_json glb multipart options environment texture; do
  inputs=("$root/tests/fuzz/corpus/$t")
  [ -d "$root/tests/fuzz/regressions/$t" ] && inputs+=("$root/tests/fuzz/regressions/$t")
  if ! LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp$(unwind_option "$t") \
    "$build/tests/fuzz/fuzz_$t" -runs=0 "${inputs[@]}" >"$build/replay-$t.log" 2>&1; then
    echo "fuzz ci: replay of $t failed:" >&2
    tail -40 "$build/replay-$t.log" >&2
    status=1
  fi
done
SWATCHD_FUZZ_BUILD=$build SWATCHD_FUZZ_RECORD=0 SWATCHD_FUZZ_LANES=2 \
  bash "$root/tests/fuzz/run.sh" all "$seconds" || status=1
echo "fuzz ci: total $((SECONDS - start)) s, status $status"
exit $status
