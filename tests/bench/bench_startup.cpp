// Benchmark (not a test): what a worker computes before it says Hello on a cold start (an empty
// cache folder), stage by stage, in-process: the Vulkan device, the GGX table, the built-in
// default map's bake on the CPU, and its prefilter (compile, then the dispatches). Each stage
// runs --runs times after one warm-up run (which compiles), medians printed; under callgrind
// every timed stage is dumped apart (its name), so its counts are the stage's alone.
//   LP_NUM_THREADS=1 build/tests/bench/bench_startup [--runs N]
//   LP_NUM_THREADS=1 valgrind --tool=callgrind build/tests/bench/bench_startup --runs 1
// --only STAGE (device, ggx, bake, prefilter) times that stage alone (the ones it needs still run,
// untimed). --prefilter-samples N prefilters with N GGX samples per texel instead of preview's.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <vector>

#include "bench_process.hpp"
#include "compute/environment.hpp"
#include "compute/environment_cache.hpp"
#include "compute/lookup_tables.hpp"
#include "compute/vulkan_device.hpp"

using namespace swatchd;

namespace {

const char* only = nullptr;  // --only: the one stage timed

// Runs `stage` once (it compiles), then `runs` times timed; false when a run fails.

bool measure(const char* name, int runs, const std::function<bool()>& stage) {
  if (only != nullptr && std::strncmp(name, only, std::strlen(only)) != 0) return stage();
  const auto t_first = bench::Clock::now();
  if (!stage()) {
    std::fprintf(stderr, "%s failed\n", name);
    return false;
  }
  const double first_ms = bench::ms_since(t_first);
  std::vector<double> ms;
  for (int r = 0; r < runs; ++r) {
    CALLGRIND_ZERO_STATS;
    const auto t0 = bench::Clock::now();
    const bool ok = stage();
    ms.push_back(bench::ms_since(t0));
    CALLGRIND_DUMP_STATS_AT(name);
    if (!ok) return false;
  }
  std::printf("%-20s first %8.1f ms, then %8.1f ms (median of %d)\n", name, first_ms,
              bench::median(ms), runs);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, prefilter_samples = 0;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--runs") == 0)
      runs = std::max(1, std::atoi(argv[i + 1]));
    else if (std::strcmp(argv[i], "--only") == 0)
      only = argv[i + 1];
    else if (std::strcmp(argv[i], "--prefilter-samples") == 0)
      prefilter_samples = std::atoi(argv[i + 1]);

  std::unique_ptr<compute::Device> device;
  const bool ok_device = measure("device", runs, [&] {
    auto d = compute::Device::create("");  // no cache folder: every stage computes
    if (!d) return false;
    device = std::move(*d);
    return true;
  });
  if (!ok_device) return 1;
  if (!measure("ggx table", runs, [&] { return bool(compute::LookupTables::create(*device)); }))
    return 1;
  std::shared_ptr<const compute::EnvironmentImage> studio;
  if (!measure("bake studio (CPU)", runs, [&] {
        studio = compute::make_builtin_environment("studio");
        return studio != nullptr;
      }))
    return 1;
  compute::PrefilterSettings settings =
      compute::prefilter_settings(*api::quality_preset("preview"));
  if (prefilter_samples > 0) settings.samples = prefilter_samples;
  if (!measure("prefilter studio", runs,
               [&] { return bool(compute::prefilter_environment(*device, *studio, settings)); }))
    return 1;
  return 0;
}
