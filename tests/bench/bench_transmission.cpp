// Benchmark (not a test): the quality ladder for transmissive materials. For each preset, the
// time per swatch (256 x 256, the panel in one batch) and the 8-bit RMSE of each glass material
// against a converged Monte Carlo image of the same material (studio lighting, checker backdrop,
// model=physical). The reference: Monte Carlo, `--ref-samples` per pixel (default 4096), 128
// interior chords, at `--error-size` (default 96).
//   build/tests/bench/bench_transmission [--runs N] [--error-size N] [--ref-samples N]
// Prints a Markdown table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "api/quality.hpp"
#include "compute/renderer.hpp"

using namespace swatchd;

namespace {

struct Glass {
  std::string name;
  api::Material material;
  double ior;
};

std::vector<Glass> panel() {
  auto glass = [](float roughness, bool solid) {
    api::Material m;
    m.index = 0;
    m.base_color = {1, 1, 1, 1};
    m.metallic = 0;
    m.roughness = roughness;
    m.transmission = 1;
    m.thickness = solid ? 1.0f : 0.0f;
    return m;
  };
  std::vector<Glass> p;
  p.push_back({"solid, smooth, ior 1.5", glass(0, true), 1.5});
  p.push_back({"solid, smooth, ior 2.42", glass(0, true), 2.42});
  p.push_back({"solid, roughness 0.3, ior 1.5", glass(0.3f, true), 1.5});
  api::Material tinted = glass(0.1f, true);
  tinted.attenuation_color = {0.9f, 0.4f, 0.2f};
  tinted.attenuation_distance = 1.0;
  p.push_back({"absorbing, roughness 0.1", tinted, 1.5});
  api::Material flint = glass(0, true);
  flint.dispersion = 3.0f;  // Abbe number ~6.7, strongly dispersive
  p.push_back({"dispersive (Abbe 6.7), ior 1.6", flint, 1.6});
  p.push_back({"thin-walled, roughness 0.2", glass(0.2f, false), 1.5});
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double rmse8(const compute::DisplayImage& a, const compute::DisplayImage& b) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(a.rgba[i]) - double(b.rgba[i]);
    sum += d * d;
    ++n;
  }
  return std::sqrt(sum / double(std::max<std::size_t>(n, 1)));
}

compute::RenderResult render_or_exit(compute::Renderer& r, const compute::RenderBatch& b) {
  auto res = r.render(b);
  if (!res) {
    std::fprintf(stderr, "render failed: %s\n", res.error().detail.c_str());
    std::exit(1);
  }
  return std::move(*res);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, error_size = 96, ref_samples = 4096;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--error-size")) error_size = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--ref-samples")) ref_samples = std::atoi(argv[i + 1]);
  }
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "no renderer: %s\n", renderer.error().detail.c_str());
    return 1;
  }
  compute::Renderer& r = **renderer;
  const auto glass = panel();

  compute::RenderBatch ref;
  ref.settings.size = error_size;
  ref.settings.want_linear = false;
  ref.settings.quality = *api::quality_preset("final");
  ref.settings.quality.samples = ref_samples;
  ref.settings.quality.bounces = 128;
  for (const auto& g : glass) ref.jobs.push_back({g.material, g.ior});
  const compute::RenderResult reference = render_or_exit(r, ref);

  std::printf("| preset | ms/swatch (256 px, batch of %zu) |", glass.size());
  for (const auto& g : glass) std::printf(" %s |", g.name.c_str());
  std::printf("\n|---|---|");
  for (std::size_t i = 0; i < glass.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const char* preset : {"draft", "preview", "final"}) {
    compute::RenderBatch timed;
    timed.settings.size = 256;
    timed.settings.want_linear = false;
    timed.settings.quality = *api::quality_preset(preset);
    for (const auto& g : glass) timed.jobs.push_back({g.material, g.ior});
    std::vector<double> ms;
    for (int k = 0; k < (std::string(preset) == "final" ? 1 : runs); ++k)
      ms.push_back(render_or_exit(r, timed).render_ms / double(glass.size()));
    compute::RenderBatch err = timed;
    err.settings.size = error_size;
    const compute::RenderResult e = render_or_exit(r, err);
    std::printf("| %s | %.1f |", preset, median(ms));
    for (std::size_t i = 0; i < glass.size(); ++i)
      std::printf(" %.2f |", rmse8(e.display[i], reference.display[i]));
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf(
      "\nError: 8-bit RMSE (of 255) at %d x %d against Monte Carlo at %d samples per pixel "
      "and 128 chords; studio, checker backdrop, model=physical.\n",
      error_size, error_size, ref_samples);
  return 0;
}
