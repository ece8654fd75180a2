#!/usr/bin/env bash
# Runs the libFuzzer targets of tests/fuzz (docs/fuzzing.md says what each covers).
#
#   tests/fuzz/run.sh TARGET SECONDS   one target (gltf_json glb multipart options environment texture)
#   tests/fuzz/run.sh all SECONDS      every target in turn, SECONDS each
#   tests/fuzz/run.sh build [TARGET..] configure + build the fuzz build (and TARGETs) only
#   tests/fuzz/run.sh corpus           regenerate the seed corpus tests/fuzz/corpus (normal build)
#   tests/fuzz/run.sh report           regenerate the runs table of docs/fuzzing.md
#
# The fuzz build lives in $SWATCHD_FUZZ_BUILD (default build-fuzz): clang-14, SWATCHD_FUZZ=ON.
# Each run reads the checked-in seeds read-only and grows its own corpus in
# $SWATCHD_FUZZ_BUILD/corpus/TARGET; crashes, hangs (-timeout) and out-of-memory inputs land in
# $SWATCHD_FUZZ_BUILD/artifacts/TARGET/. Every run appends one line (date, target, seconds,
# executions, findings, artifact) to tests/fuzz/runs.tsv and regenerates docs/fuzzing.md's table,
# unless SWATCHD_FUZZ_RECORD=0 (CI). Runs under `nice -n $SWATCHD_FUZZ_NICE` (default 15).
# SWATCHD_FUZZ_LANES=2 runs `all` as two lanes side by side (a fuzzer uses one core; CI has two),
# each target still for SECONDS.
# Exit status: 0 when every run ended without a finding, 1 otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${SWATCHD_FUZZ_BUILD:-$root/build-fuzz}
nice_level=${SWATCHD_FUZZ_NICE:-15}
record=${SWATCHD_FUZZ_RECORD:-1}
targets=(gltf_json glb multipart options environment texture)
ledger=$root/tests/fuzz/runs.tsv
doc=$root/docs/fuzzing.md

usage() {
  sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
}

# The fuzz build also holds the ASan + UBSan unit and HTTP tests (deploy/test-sanitizers.sh
# asan), so CI compiles the instrumented libraries once. -O1 -gline-tables-only: OSS-Fuzz's flags,
# quick to build and enough for symbolized stacks. Extra arguments are more targets to build.
build_fuzzers() {
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
      -DSWATCHD_FUZZ=ON -DSWATCHD_BUILD_TESTS=ON -DSWATCHD_BUILD_BENCH=OFF \
      ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} >/dev/null
  fi
  nice -n "$nice_level" cmake --build "$build" -j2 --target "${targets[@]/#/fuzz_}" "$@" >/dev/null
}

# The runs table of docs/fuzzing.md, between its two marker lines, from tests/fuzz/runs.tsv.
report() {
  [ -f "$ledger" ] || { echo "run.sh: no $ledger yet" >&2; return 0; }
  local table
  table=$(awk -F'\t' -v targets="${targets[*]}" '
    NR == 1 { next }  # header
    { runs[$2]++; secs[$2] += $3; execs[$2] += $4; found[$2] += $5; total += $4
      if ($5 > 0) { art[$2] = art[$2] (art[$2] ? ", " : "") $6 } }
    END {
      print "| target | runs | seconds | executions | exec/s | crashes + hangs + OOMs | artifacts |"
      print "|---|---:|---:|---:|---:|---:|---|"
      n = split(targets, t, " ")
      for (i = 1; i <= n; i++) { k = t[i]
        rate = secs[k] > 0 ? int(execs[k] / secs[k]) : 0
        printf "| %s | %d | %d | %d | %d | %d | %s |\n", k, runs[k], secs[k], execs[k], rate, found[k], art[k] ? art[k] : "-" }
      printf "\nTotal: %d executions.\n", total }' "$ledger")
  local begin='<!-- runs:begin (tests/fuzz/run.sh report) -->' end='<!-- runs:end -->'
  [ -f "$doc" ] && grep -qF "$begin" "$doc" || { echo "run.sh: $doc lacks the runs markers" >&2; return 1; }
  local tmp
  tmp=$(mktemp "$doc.XXXXXX")
  TABLE="$table" awk -v b="$begin" -v e="$end" '
    $0 == b { print; print ENVIRON["TABLE"]; skip = 1; next }
    $0 == e { skip = 0 }
    !skip { print }' "$doc" >"$tmp" && mv "$tmp" "$doc"
}

# One target for SECONDS; prints "<seconds taken> <executions> <findings> <artifact>".
fuzz_one() {
  local target=$1 seconds=$2
  local exe=$build/tests/fuzz/fuzz_$target work=$build/corpus/$target art=$build/artifacts/$target
  local log=$build/logs/$target-$(date +%Y%m%dT%H%M%S).log
  mkdir -p "$work" "$art" "$build/logs"
  local dict=()  # glTF keywords for the three targets whose input holds glTF JSON
  case $target in gltf_json | glb | multipart) dict=(-dict="$root/tests/fuzz/gltf.dict") ;; esac
  local start unwind=""
  # The targets that reach OpenImageIO need the slow unwinder for their leak suppression
  # (tests/sanitizers/lsan.supp).
  case $target in texture | environment) unwind=":fast_unwind_on_malloc=0" ;; esac
  start=$(date +%s)
  local before
  before=$(ls "$art" | wc -l)
  set +e
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
  LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0$unwind} \
    nice -n "$nice_level" "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 \
      -print_final_stats=1 -artifact_prefix="$art/" "${dict[@]}" "$work" \
      "$root/tests/fuzz/corpus/$target" >"$log" 2>&1
  local rc=$?
  set -e
  local took=$(($(date +%s) - start))
  local execs
  execs=$(awk '/stat::number_of_executed_units/ { n = $NF } END { print n + 0 }' "$log")
  local artifact=-
  local findings=0
  if [ "$(ls "$art" | wc -l)" -gt "$before" ] || [ $rc -ne 0 ]; then
    findings=1
    artifact=$(ls -t "$art" | head -1)
    echo "run.sh: $target: finding (exit $rc), log $log, artifact ${artifact:-none}" >&2
  fi
  echo "$took $execs $findings ${artifact:--}"
}

[ $# -ge 1 ] || usage
case $1 in
  build) shift; build_fuzzers "$@"; exit 0 ;;
  report) report; exit 0 ;;
  corpus)
    normal=${SWATCHD_BUILD:-$root/build}
    cmake --build "$normal" -j2 --target fuzz_make_corpus >/dev/null
    rm -rf "$root/tests/fuzz/corpus"
    "$normal/tests/fuzz/fuzz_make_corpus" "$root/tests/fuzz/corpus"
    exit 0 ;;
  all) selected=("${targets[@]}") ;;
  *)
    [[ " ${targets[*]} " == *" $1 "* ]] || { echo "run.sh: unknown target $1" >&2; usage; }
    selected=("$1") ;;
esac
seconds=${2:-}
[[ $seconds =~ ^[0-9]+$ ]] || usage

build_fuzzers
# One lane: the given targets in turn. Exit status 1 if any had a finding.
lane() {
  local status=0 t took execs findings artifact
  for t in "$@"; do
    read -r took execs findings artifact < <(fuzz_one "$t" "$seconds")
    printf 'run.sh: %-12s %6ss %12s executions, %s finding(s)\n' "$t" "$took" "$execs" "$findings"
    [ "$findings" -eq 0 ] || status=1
    if [ "$record" = 1 ]; then
      exec 9>>"$build/runs.lock"  # two lanes of run.sh may record at once
      flock 9
      [ -f "$ledger" ] || printf 'date\ttarget\tseconds\texecutions\tfindings\tartifact\n' >"$ledger"
      printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$t" "$took" "$execs" \
        "$findings" "$artifact" >>"$ledger"
      report
      flock -u 9
    fi
  done
  return $status
}

if [ "${SWATCHD_FUZZ_LANES:-1}" = 2 ] && [ ${#selected[@]} -gt 1 ]; then
  first=() second=()
  for i in "${!selected[@]}"; do
    if ((i % 2 == 0)); then first+=("${selected[$i]}"); else second+=("${selected[$i]}"); fi
  done
  lane "${first[@]}" &
  pid=$!
  status=0
  lane "${second[@]}" || status=1
  wait "$pid" || status=1
  exit $status
fi
lane "${selected[@]}"
