#!/usr/bin/env bash
# CI job: the unit and HTTP tests under sanitizers.
#
#   deploy/test-sanitizers.sh asan   test_api and test_server (units, HTTP, e2e over lavapipe)
#                                    under ASan + UBSan, from the clang fuzz build (build-fuzz/,
#                                    tests/fuzz/run.sh build), which tests/fuzz/ci.sh then reuses
#   deploy/test-sanitizers.sh tsan   build-tsan/ (gcc, -DSWATCHD_TSAN=ON): test_server
#   deploy/test-sanitizers.sh        both, asan first
#   deploy/test-sanitizers.sh asan-build | tsan-build
#                                    only that job's build (.ci/run starts both early)
#
# Any report fails the run (halt_on_error), leaks included. Suppressions, each with its reason,
# are in tests/sanitizers/ (only driver and system-library frames). Not run here: test_compute
# (every test is a lavapipe render or sweep: physics, quality, stability, transmission,
# textures; minutes each under a sanitizer and none of it is request-facing code), the
# benchmarks, and under TSan the test_api suite (single-threaded code). Each gtest binary runs
# as two shards in parallel (2 cores). Times per phase are printed; docs/fuzzing.md has them.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
supp=$root/tests/sanitizers
export SWATCHD_SHARED_DIR=${SWATCHD_SHARED_DIR:-$(cd "$root/.." && pwd)/shared}
export MESA_SHADER_CACHE_DISABLE=true

# build DIR TARGET... (configure once). -O1: the usual sanitizer trade, faster to build. -g1: line
# tables and function names only (no variable info), all a report's stack needs; it compiles a
# test file in about 60 % of the CPU time of -g.
build() {
  local dir=$1
  shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
      -DSWATCHD_BUILD_TESTS=ON \
      -DSWATCHD_BUILD_BENCH=OFF "${extra_cmake[@]}" \
      ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} \
      >/dev/null
  fi
  cmake --build "$dir" -j2 --target "$@" >/dev/null
}

# A gtest binary as two shards in parallel; fails if either does.
run_sharded() {
  local exe=$1
  shift
  local pids=() status=0
  for i in 0 1; do
    GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$i "$exe" --gtest_brief=1 "$@" \
      >"$exe.shard$i.log" 2>&1 &
    pids+=($!)
  done
  for i in 0 1; do
    if ! wait "${pids[$i]}"; then
      status=1
      echo "test-sanitizers: $(basename "$exe") shard $i failed:" >&2
      tail -60 "$exe.shard$i.log" >&2
    fi
  done
  grep -h "PASSED\|FAILED\|SKIPPED" "$exe".shard*.log | sed "s|^|  $(basename "$exe"): |" || true
  return $status
}

# test_server tests left out under a sanitizer, each for its reason. Time bounds set for an
# optimized build: a cache hit >= 10x faster than a render, a stopped or spinning worker killed
# within 100 ms of its deadline, a deadline answered in time.
timing_bound=(
  '*AtLeastTenTimesFaster'
  'WorkerPool.AStoppedWorkerIsKilledAtTheDeadlineAndOthersAreUnaffected'
  'WorkerPool.ASpinningWorkerIsFreedWithin100MsOfTheDeadline'
  'ServeProcess.TimeoutMsEndsASlowRenderWith503DeadlineExceededByTheDeadline'
)
# The long GPU sweep over every Khronos sample in ../shared (6.5 min in Release, past its read
# timeouts under TSan); the Release suite runs it.
shared_sweep='E2eShared.*'
# Checks that the HTTP process maps no Vulkan driver. Under ASan, LD_PRELOAD (below) maps
# lavapipe into every process; under TSan, Debian's gcc links without --as-needed whenever
# -fsanitize is given (`gcc -dumpspecs`), so the binary keeps libvulkan as a NEEDED library and
# every process maps it. The Release suite runs it.
vulkan_map='ServeProcess.RendersInAWorkerAndTheHttpProcessLoadsNoVulkanDriver'
# Reads glibc's heap (mallinfo2) after setting it (server/heap_policy.hpp): a sanitizer's
# allocator replaces that heap. The Release suite runs it.
heap_policy='HeapPolicy.*'
asan_skip=("${timing_bound[@]}" "$shared_sweep" "$vulkan_map" "$heap_policy")
tsan_skip=("${timing_bound[@]}" "$shared_sweep" "$vulkan_map" "$heap_policy"
  # TSan's shadow memory multiplies a process's resident set (the small render that must pass
  # reached 267 MiB against the test's 256 MiB limit)
  'WorkerPool.AWorkerPastItsMemoryLimitIsKilled'
)

asan_dir=${SWATCHD_FUZZ_BUILD:-$root/build-fuzz}  # the clang build the fuzz targets share
asan_build() {  # the packages are installed by the caller
  SWATCHD_FUZZ_BUILD=$asan_dir SWATCHD_FUZZ_NICE=0 bash "$root/tests/fuzz/run.sh" build test_api test_server
}

asan() {
  local dir=$asan_dir start=$SECONDS
  bash "$root/deploy/install-deps.sh" --fuzz
  asan_build
  echo "test-sanitizers: asan build $((SECONDS - start)) s"
  # The Vulkan loader dlcloses lavapipe at vkDestroyInstance; what the driver's globals still held
  # then looks leaked from "<unknown module>", which no suppression can name. Preloading the
  # driver keeps it resident, so LSan sees those blocks as reachable (tests/sanitizers/lsan.supp).
  # The ASan runtime is then not first in the library list, which is harmless here.
  local lvp
  lvp=$(ls /usr/lib/*/libvulkan_lvp.so 2>/dev/null | head -1)
  export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:verify_asan_link_order=0
  export LD_PRELOAD=$lvp
  export LSAN_OPTIONS=suppressions=$supp/lsan.supp:print_suppressions=0
  export UBSAN_OPTIONS=suppressions=$supp/ubsan.supp:halt_on_error=1:print_stacktrace=1
  local status=0 t0=$SECONDS
  run_sharded "$dir/tests/test_api" || status=1
  run_sharded "$dir/tests/test_server" --gtest_filter="-$(IFS=:; echo "${asan_skip[*]}")" ||
    status=1
  echo "test-sanitizers: asan tests $((SECONDS - t0)) s, status $status"
  unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS LD_PRELOAD
  return $status
}

tsan_build() {
  extra_cmake=(-DSWATCHD_TSAN=ON)
  build "$root/build-tsan" test_server
}

tsan() {
  local dir=$root/build-tsan start=$SECONDS
  tsan_build
  echo "test-sanitizers: tsan build $((SECONDS - start)) s"
  export TSAN_OPTIONS=suppressions=$supp/tsan.supp:halt_on_error=1:second_deadlock_stack=1
  local status=0 t0=$SECONDS
  run_sharded "$dir/tests/test_server" --gtest_filter="-$(IFS=:; echo "${tsan_skip[*]}")" ||
    status=1
  echo "test-sanitizers: tsan tests $((SECONDS - t0)) s, status $status"
  unset TSAN_OPTIONS
  return $status
}

case ${1:-all} in
  asan) asan ;;
  tsan) tsan ;;
  asan-build) asan_build ;;
  tsan-build) tsan_build ;;
  all)
    s=0
    asan || s=1
    tsan || s=1
    exit $s ;;
  *) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
