// The build-time sheen albedo table (compute/sheen_albedo.hpp) against an integration of the
// same lobe by another method: uniform hemisphere Monte Carlo over directions (not the
// generator's midpoint rule over cos theta and phi), and its bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "compute/sheen_albedo.hpp"

namespace {

using swatchd::compute::kSheenAlbedo;
using swatchd::compute::kSheenLutSize;

// E(mu_v, r) = Int Charlie D(h) Ashikhmin V (n.l) dl over the hemisphere, by uniform sampling.
double sheen_albedo_mc(double mu_v, double r, int samples) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const double inv_alpha = 1 / (r * r);
  const double v[3] = {std::sqrt(1 - mu_v * mu_v), 0, mu_v};
  double sum = 0;
  for (int k = 0; k < samples; ++k) {
    const double z = u(rng), phi = 2 * M_PI * u(rng), s = std::sqrt(1 - z * z);
    const double l[3] = {s * std::cos(phi), s * std::sin(phi), z};
    double h[3] = {v[0] + l[0], v[1] + l[1], v[2] + l[2]};
    const double len = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    const double sin2 = 1 - (h[2] / len) * (h[2] / len);
    const double d = (2 + inv_alpha) * std::pow(std::max(sin2, 0.0), 0.5 * inv_alpha) / (2 * M_PI);
    const double vis = 1 / (4 * (z + mu_v - z * mu_v));
    sum += d * vis * z * (2 * M_PI);  // pdf of uniform hemisphere directions: 1 / (2 pi)
  }
  return sum / samples;
}

double table(int i, int j) {
  return kSheenAlbedo[j * kSheenLutSize + i];
}

TEST(SheenAlbedo, EveryEntryIsFiniteAndNotNegative) {
  for (int k = 0; k < kSheenLutSize * kSheenLutSize; ++k) {
    EXPECT_TRUE(std::isfinite(kSheenAlbedo[k])) << k;
    EXPECT_GE(kSheenAlbedo[k], 0.0f) << k;
  }
}

TEST(SheenAlbedo, MatchesAMonteCarloIntegralOfTheLobe) {
  // Rows (roughness) and columns (N.V) across the table, away from grazing N.V = 0, where
  // uniform sampling converges slowly.
  for (int j : {0, 10, 20, kSheenLutSize - 1})
    for (int i : {6, 16, kSheenLutSize - 1}) {
      const double r = 0.07 + 0.93 * j / (kSheenLutSize - 1);
      const double mu = double(i) / (kSheenLutSize - 1);
      const double mc = sheen_albedo_mc(mu, r, 400000);
      EXPECT_NEAR(table(i, j), mc, 0.01 + 0.02 * mc) << "r " << r << " N.V " << mu;
    }
}

}  // namespace
