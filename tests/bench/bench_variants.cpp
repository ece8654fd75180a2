// Benchmark (not a test): what the per-material shader variants save, and what a variant costs
// to compile. Through the compute renderer directly (no HTTP), 256 x 256, preview quality.
//   build/tests/bench/bench_variants [--runs N] [--size N] [--batch N]
// Rows: time per swatch of a plain material with its own variant and through the all-features
// kernel (every FEATURE_* and TEXTURE_* compiled in, switched off at run time by the factors);
// the same for a clear-coated and a glass material; and the first use of a variant (glslang +
// pipeline creation + render) against a cached one. Prints a Markdown table of medians.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "compute/renderer.hpp"

using namespace swatchd;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

api::Material material(const std::string& kind) {
  api::Material m;
  m.index = 0;
  m.name = kind;
  m.base_color = {0.8f, 0.4f, 0.2f, 1};
  m.metallic = 0;
  m.roughness = 0.4f;
  if (kind == "clearcoat") m.clearcoat = 1, m.clearcoat_roughness = 0.1f;
  if (kind == "glass")
    m.transmission = 1, m.thickness = 1, m.roughness = 0, m.base_color = {1, 1, 1, 1};
  return m;
}

double ms_per_swatch(compute::Renderer& r, const api::Material& m, bool all_features, int size,
                     int batch, int runs) {
  compute::RenderBatch b;
  b.settings.size = size;
  b.settings.all_features = all_features;
  for (int i = 0; i < batch; ++i) b.jobs.push_back({m, 1.2 + 0.05 * i});
  (void)r.render(b);  // warm: compile the variant
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    auto res = r.render(b);
    if (!res) {
      std::fprintf(stderr, "render failed: %s\n", res.error().detail.c_str());
      std::exit(1);
    }
    t.push_back(res->render_ms / batch);
  }
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7, size = 256, batch = 16;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--batch")) batch = std::atoi(argv[i + 1]);
  }
  // Cold compiles: Mesa's on-disk shader cache would otherwise turn a second run's "first use"
  // into a cache hit (ctest sets the same).
  setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "no renderer: %s\n", renderer.error().detail.c_str());
    return 1;
  }
  compute::Renderer& r = **renderer;
  std::printf(
      "| material | own variant, ms/swatch | all-features kernel, ms/swatch | ratio "
      "|\n|---|---|---|---|\n");
  for (const char* kind : {"plain", "clearcoat", "glass"}) {
    const api::Material m = material(kind);
    const double own = ms_per_swatch(r, m, false, size, batch, runs);
    const double all = ms_per_swatch(r, m, true, size, batch, runs);
    std::printf("| %s | %.2f | %.2f | %.2fx |\n", kind, own, all, all / own);
  }

  // Compile cost: distinct feature sets, each rendered once fresh and once cached (one swatch).
  std::vector<double> first, cached;
  const std::vector<std::vector<std::string>> sets = {{"clearcoat"},
                                                      {"sheen"},
                                                      {"iridescence"},
                                                      {"clearcoat", "sheen"},
                                                      {"sheen", "iridescence"},
                                                      {"clearcoat", "iridescence"},
                                                      {"clearcoat", "sheen", "iridescence"}};
  for (const auto& set : sets) {
    api::Material m = material("plain");
    for (const auto& f : set) {
      if (f == "clearcoat") m.clearcoat = 1;
      if (f == "sheen") m.sheen_color = {0.5f, 0.5f, 0.5f};
      if (f == "iridescence") m.iridescence = 1;
    }
    compute::RenderBatch b;
    b.settings.size = size;
    b.settings.quality.lighting = api::Lighting::Draft;  // variants no other row compiled
    b.jobs.push_back({m, 1.5});
    auto a = r.render(b);
    auto c = r.render(b);
    if (!a || !c || a->variants_compiled != 1 || c->variants_compiled != 0) {
      std::fprintf(stderr, "compile-cost run did not compile exactly once\n");
      return 1;
    }
    first.push_back(a->render_ms);
    cached.push_back(c->render_ms);
  }
  std::printf("\n| variant use | render call, ms (median of %zu feature sets) |\n|---|---|\n",
              sets.size());
  std::printf("| first (compile + pipeline + render) | %.1f |\n| cached | %.1f |\n", median(first),
              median(cached));

  // One batch whose swatches need 6 variants no earlier row compiled (model=gltf): what a first
  // request with many feature sets pays (variants compile one after another).
  compute::RenderBatch b;
  b.settings.size = size;
  b.settings.model = api::Model::Gltf;
  for (const auto& set : sets) {
    if (set.size() == 3) continue;
    api::Material m = material("plain");
    for (const auto& f : set) {
      if (f == "clearcoat") m.clearcoat = 1;
      if (f == "sheen") m.sheen_color = {0.5f, 0.5f, 0.5f};
      if (f == "iridescence") m.iridescence = 1;
    }
    b.jobs.push_back({m, 1.5});
  }
  auto fresh = r.render(b);
  auto warm = r.render(b);
  if (!fresh || !warm) return 1;
  std::printf(
      "| a batch needing %d new variants: first | %.1f |\n| the same batch: cached | %.1f |\n",
      fresh->variants_compiled, fresh->render_ms, warm->render_ms);
  return 0;
}
