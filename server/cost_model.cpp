#include "server/cost_model.hpp"

#include <algorithm>

namespace swatchd::server {
namespace {

// Calibration. Feature factors are ratios measured by
//   nice -n 10 build/tests/bench/bench_cost --runs 5
// on the 2-core development machine under a load average of about 20 (so absolute times were
// ~15x idle; ratios within one run hold better). Absolute rates are anchored on idle figures of
// the same machine: a 256^2 preview swatch renders in 12 ms (issue 9's bench_swatches), one
// 256^2 reference swatch (4096 samples, fp64) in 7.6 s (issue 13). That run printed:
//   smooth transmission 1540 ms vs plain 768 ms; rough 10382 vs 728; rough volume 18432 vs 768;
//   clearcoat 1163 vs 744; sheen 720 vs 749; iridescence 3382 vs 3035 (split sum, 4 x 256^2);
//   Monte Carlo 2 x 64^2 x 64 samples: plain 8200 ms, volume 21548 ms.
constexpr double kFixedMs = 2;                     // per dispatch: setup, readback
constexpr double kSplitSumMsPerMpix = 183;         // 12 ms / 0.0655 Mpix
constexpr double kMonteCarloMsPerMpixSample = 28;  // 7.6 s / (0.0655 Mpix x 4096); fp32 as fp64
constexpr double kFp64Factor = 1;  // not resolved by the loaded run (it measured 0.78)
constexpr double kMonteCarloVolumeFactor = 2.63;
constexpr double kSmoothTransmissionFactor = 2.03;
constexpr double kRoughTransmissionFactor = 14.56;  // at 16 paths
constexpr double kVolumeFactor = 24.49;             // rough, at 16 paths
constexpr double kClearcoatFactor = 1.58;
constexpr double kSheenFactor = 1;  // measured 0.96
constexpr double kIridescenceFactor = 1.12;

// Split sum, aa = n: n x n samples in silhouette pixels only (about 2% of the image).
double split_sum_aa_factor(int aa) {
  return aa <= 1 ? 1.0 : 1.0 + 0.02 * double(aa) * double(aa);
}

// The cost of one job relative to a plain material, split sum.
double split_sum_factor(const api::Material& m, const api::Quality& q) {
  double f = 1;
  if (m.transmission > 0) {
    const bool rough = m.roughness > 0;
    const double paths = rough ? double(std::max(1, q.transmission_samples)) / 16.0 : 1.0;
    if (m.volume && m.thickness > 0)
      f += (kVolumeFactor - 1) * paths;
    else
      f += ((rough ? kRoughTransmissionFactor : kSmoothTransmissionFactor) - 1) * paths;
  }
  if (m.clearcoat > 0) f += kClearcoatFactor - 1;
  if (m.sheen_color[0] > 0 || m.sheen_color[1] > 0 || m.sheen_color[2] > 0) f += kSheenFactor - 1;
  if (m.iridescence > 0) f += kIridescenceFactor - 1;
  return std::max(1.0, f);
}

// Monte Carlo, relative to a plain material: a transmissive ball follows its interior chords
// (measured at 64 bounces; more cost proportionally).
double monte_carlo_factor(const api::Material& m, const api::Quality& q) {
  double f = 1;
  if (m.transmission > 0)
    f += (kMonteCarloVolumeFactor - 1) * std::max(1.0, double(q.bounces) / 64.0);
  if (m.clearcoat > 0) f += kClearcoatFactor - 1;
  if (m.sheen_color[0] > 0 || m.sheen_color[1] > 0 || m.sheen_color[2] > 0) f += kSheenFactor - 1;
  if (m.iridescence > 0) f += kIridescenceFactor - 1;
  return f;
}

}  // namespace

CostEstimate estimate_cost(const compute::RenderBatch& batch) {
  const auto& s = batch.settings;
  const double mpix = double(s.size) * double(s.size) / 1e6;
  const bool mc = s.quality.integrator == api::Integrator::MonteCarlo;
  // target_error > 0 stops early, but may take every sample: admission plans for the cap.
  const double samples = mc ? double(std::max(1, s.quality.samples)) : 1.0;
  CostEstimate e;
  e.ms = kFixedMs;
  for (const auto& job : batch.jobs) {
    e.megapixel_samples += mpix * samples;
    if (mc)
      e.ms += mpix * samples * kMonteCarloMsPerMpixSample *
              (s.quality.precision == api::Precision::Fp64 ? kFp64Factor : 1.0) *
              monte_carlo_factor(job.material, s.quality);
    else
      e.ms += mpix * kSplitSumMsPerMpix * split_sum_aa_factor(s.quality.aa) *
              split_sum_factor(job.material, s.quality);
  }
  return e;
}

}  // namespace swatchd::server
