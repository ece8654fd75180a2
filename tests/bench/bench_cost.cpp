// Benchmark (not a test): calibrates the scheduler's cost model (server/cost_model.cpp) on this
// machine with the real renderer in-process: ms per megapixel for the split sum, ms per
// megapixel-sample for Monte Carlo (fp32 and fp64), and each feature's factor over a plain
// material. Prints the constants as C++; server/cost_model.cpp keeps them with this command:
//   nice -n 10 build/tests/bench/bench_cost [--runs N]
#include <algorithm>
#include <chrono>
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

api::Material plain() {
  api::Material m;
  m.base_color = {0.8f, 0.4f, 0.2f, 1};
  m.metallic = 0;
  m.roughness = 0.4f;
  return m;
}

compute::RenderBatch batch_of(const api::Material& m, int jobs, int size, const api::Quality& q) {
  compute::RenderBatch b;
  for (int i = 0; i < jobs; ++i) b.jobs.push_back({m, 1.5});
  b.settings.size = size;
  b.settings.quality = q;
  b.settings.want_linear = false;
  return b;
}

// Median wall time of render() after one warm-up (which compiles the variant).
double time_ms(compute::Renderer& r, const compute::RenderBatch& b, int runs) {
  if (!r.render(b)) {
    std::fprintf(stderr, "render failed\n");
    std::exit(1);
  }
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto res = r.render(b);
    t.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!res) std::exit(1);
  }
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[i + 1]));
  auto renderer = compute::create_vulkan_renderer({});
  if (!renderer) {
    std::fprintf(stderr, "%s\n", renderer.error().detail.c_str());
    return 1;
  }
  compute::Renderer& r = **renderer;
  const api::Quality preview = *api::quality_preset("preview");

  // Split sum: a fixed cost per request plus a cost per pixel (two sizes, two batch sizes).
  const double one = time_ms(r, batch_of(plain(), 1, 256, preview), runs);
  const double eight = time_ms(r, batch_of(plain(), 8, 256, preview), runs);
  const double mpix8 = 8 * 256.0 * 256.0 / 1e6, mpix1 = 256.0 * 256.0 / 1e6;
  const double ss_per_mpix = (eight - one) / (mpix8 - mpix1);
  const double fixed = std::max(0.0, one - ss_per_mpix * mpix1);

  // Features, split sum, 4 swatches at 256: factor over plain.
  auto feature = [&](const char* name, api::Material m) {
    const double base = time_ms(r, batch_of(plain(), 4, 256, preview), runs);
    const double with = time_ms(r, batch_of(m, 4, 256, preview), runs);
    const double f = (with - fixed) / std::max(1e-3, base - fixed);
    std::printf("  // %-22s split sum %7.2f ms vs plain %7.2f ms (4 x 256^2)\n", name, with, base);
    return f;
  };
  api::Material smooth_glass = plain();
  smooth_glass.transmission = 1;
  smooth_glass.roughness = 0;
  api::Material rough_glass = smooth_glass;
  rough_glass.roughness = 0.3f;
  api::Material ball = rough_glass;
  ball.volume = true;
  ball.thickness = 1;
  api::Material coat = plain();
  coat.clearcoat = 1;
  api::Material sheen = plain();
  sheen.sheen_color = {1, 1, 1};
  sheen.sheen_roughness = 0.5f;
  api::Material film = plain();
  film.iridescence = 1;
  std::printf("// Measured by: nice -n 10 build/tests/bench/bench_cost --runs %d\n", runs);
  const double f_smooth = feature("smooth transmission", smooth_glass);
  const double f_rough = feature("rough transmission", rough_glass);
  const double f_volume = feature("rough volume", ball);
  const double f_coat = feature("clearcoat", coat);
  const double f_sheen = feature("sheen", sheen);
  const double f_film = feature("iridescence", film);

  // Monte Carlo: per megapixel-sample, 2 swatches at 64^2, 64 samples.
  api::Quality mc = *api::quality_preset("final");
  mc.quadrature_tolerance = 0;  // Monte Carlo for every material
  mc.samples = 64;
  mc.target_error = 0;
  const double mc_ms = time_ms(r, batch_of(plain(), 2, 64, mc), runs);
  const double mc_mps = 2 * 64.0 * 64.0 * 64 / 1e6;
  api::Quality mc64 = mc;
  mc64.precision = api::Precision::Fp64;
  const double mc64_ms = time_ms(r, batch_of(plain(), 2, 64, mc64), runs);
  const double mc_ball_ms = time_ms(r, batch_of(ball, 2, 64, mc), runs);

  std::printf("// split sum: 1 x 256^2 %.2f ms, 8 x 256^2 %.2f ms\n", one, eight);
  std::printf("// Monte Carlo 2 x 64^2 x 64 samples: fp32 %.2f ms, fp64 %.2f ms, ball %.2f ms\n",
              mc_ms, mc64_ms, mc_ball_ms);
  std::printf("constexpr double kFixedMs = %.2f;\n", fixed);
  std::printf("constexpr double kSplitSumMsPerMpix = %.2f;\n", ss_per_mpix);
  std::printf("constexpr double kMonteCarloMsPerMpixSample = %.3f;\n",
              std::max(0.0, mc_ms - fixed) / mc_mps);
  std::printf("constexpr double kFp64Factor = %.2f;\n",
              std::max(0.0, mc64_ms - fixed) / std::max(1e-3, mc_ms - fixed));
  std::printf("constexpr double kMonteCarloVolumeFactor = %.2f;\n",
              std::max(0.0, mc_ball_ms - fixed) / std::max(1e-3, mc_ms - fixed));
  std::printf("constexpr double kSmoothTransmissionFactor = %.2f;\n", f_smooth);
  std::printf("constexpr double kRoughTransmissionFactor = %.2f;  // at 16 paths\n", f_rough);
  std::printf("constexpr double kVolumeFactor = %.2f;  // rough, at 16 paths\n", f_volume);
  std::printf("constexpr double kClearcoatFactor = %.2f;\n", f_coat);
  std::printf("constexpr double kSheenFactor = %.2f;\n", f_sheen);
  std::printf("constexpr double kIridescenceFactor = %.2f;\n", f_film);
  return 0;
}
