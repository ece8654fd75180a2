// Benchmark (not a test): the split-sum kernel of a plain preview batch alone, in-process, the
// variant compiled (and the environment table built) by a warm-up render first; --no-table
// renders without the table (compute/environment_table.hpp). Prints ms per swatch (render_ms /
// swatches) for one swatch and for a batch of 8 materials x 8 IORs (bench_swatches' batch). Under
// callgrind the timed renders are dumped apart (the part named "timed", every thread: lavapipe runs
// the kernel on its own), without the warm-up's LLVM compile, which Mesa's shader cache cannot skip
// under valgrind: its counts are the kernel's and the request's fixed cost, independent of the
// machine's load. The cache folder is serve's (SWATCHD_PIPELINE_CACHE_DIR), so the prefiltered
// environment is read, not recomputed under valgrind.
//   LP_NUM_THREADS=1 valgrind --tool=callgrind build/tests/bench/bench_kernel --runs 1
//   LP_NUM_THREADS=1 build/tests/bench/bench_kernel [--runs N] [--batch 1|8] [--no-table]
#include <valgrind/callgrind.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "compute/pipeline_cache.hpp"
#include "compute/renderer.hpp"

using namespace swatchd;

namespace {

// bench_swatches' plain materials: material i of count.
api::Material material(int i, int count) {
  const float t = count > 1 ? float(i) / float(count - 1) : 0.5f;
  api::Material m;
  m.base_color = {0.8f, 0.3f + 0.5f * t, 0.2f, 1};
  m.metallic = i % 2 ? 1.0f : 0.0f;
  m.roughness = t;
  m.ior = 1.2 + t;
  return m;
}

compute::RenderBatch batch_of(int materials) {
  static const double iors[] = {1.0, 1.2, 1.33, 1.5, 1.76, 2.0, 2.42, 0};
  compute::RenderBatch b;
  for (int i = 0; i < materials; ++i)
    for (int k = 0; k < (materials > 1 ? 8 : 1); ++k)
      b.jobs.push_back({material(i, materials), materials > 1 ? iors[k] : 1.5});
  b.settings.size = 256;
  b.settings.quality = *api::quality_preset("preview");
  b.settings.want_linear = false;
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5, materials = 8;
  bool table = true;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--no-table") == 0) table = false;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--batch") == 0) materials = std::max(1, std::atoi(argv[i + 1]));
  }
  compute::RendererConfig config;
  config.cache_dir =
      compute::pipeline_cache_dir([](const char* name) { return std::getenv(name); });
  auto renderer = compute::create_vulkan_renderer(config);
  if (!renderer) {
    std::fprintf(stderr, "%s\n", renderer.error().detail.c_str());
    return 1;
  }
  compute::RenderBatch b = batch_of(materials);
  b.settings.environment_table = table;
  if (!(*renderer)->render(b)) return 1;  // compiles the variant, prefilters the environment
  std::vector<double> ms;
  CALLGRIND_DUMP_STATS_AT("warm-up");
  for (int i = 0; i < runs; ++i) {
    auto res = (*renderer)->render(b);
    if (!res) return 1;
    ms.push_back(res->render_ms / double(b.jobs.size()));
  }
  CALLGRIND_DUMP_STATS_AT("timed");
  std::sort(ms.begin(), ms.end());
  std::printf("%zu swatches per render, %d runs: render per swatch %.2f ms (median), %.2f (min)\n",
              b.jobs.size(), runs, ms[ms.size() / 2], ms.front());
  return 0;
}
