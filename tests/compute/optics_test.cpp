// transmission.glsl's interface optics on the GPU (through compute/shaders/optics_probe.comp)
// against the textbook formulas computed here: the exact unpolarised Fresnel reflectance, Snell's
// law, and total internal reflection exactly where sin(theta_t) would exceed 1. (A smooth ball
// never reaches it: the far side is met at theta_t, sin(theta_t) = sin(theta_i) / n < 1 / n; only
// tilted microfacets of a rough ball reflect totally, which transmission_test's truncation shows.)
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "compute/vulkan_device.hpp"
#include "tests/compute/probe_device.hpp"

namespace swatchd::compute {
namespace {

Device& device() {
  return probe_device();
}

struct Optics {
  float fresnel, refracted, snell, cos_t;
};

std::vector<Optics> probe(const std::vector<std::array<float, 2>>& q) {
  constexpr Workgroup kWorkgroup{64, 1};
  auto kernel = device().kernel("optics_probe.comp", {}, {kWorkgroup, sizeof(std::int32_t), {}});
  EXPECT_TRUE(kernel) << (kernel ? "" : kernel.error().detail);
  auto in = device().create_buffer(q.size() * 8);
  auto out = device().create_buffer(q.size() * 16);
  EXPECT_TRUE(in && out);
  std::memcpy((*in)->data(), q.data(), q.size() * 8);
  const std::int32_t count = std::int32_t(q.size());
  auto st =
      device().run({{*kernel,
                     {{Binding::ProbeQueries, in->get()}, {Binding::ProbeResults, out->get()}},
                     push_bytes(count),
                     groups_for(q.size(), kWorkgroup.x),
                     1,
                     1}});
  EXPECT_TRUE(st);
  std::vector<Optics> r(q.size());
  std::memcpy(r.data(), (*out)->data(), q.size() * 16);
  return r;
}

// Textbook: unpolarised dielectric reflectance, eta = n_t / n_i; 1 under TIR.
double fresnel(double cos_i, double eta) {
  const double sin2_t = (1 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin2_t);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

TEST(Optics, FresnelAndSnellMatchTheTextbookBothWays) {
  std::vector<std::array<float, 2>> q;
  for (double n : {1.0, 1.0 + 1e-7, 1.33, 1.5, 2.42, 1e8})
    for (double eta : {n, 1.0 / n})  // entering the denser side, and leaving it
      for (int k = 0; k <= 100; ++k) q.push_back({float(k / 100.0), float(eta)});
  const auto r = probe(q);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double cos_i = q[i][0], eta = q[i][1];
    const double expected = fresnel(cos_i, eta);
    SCOPED_TRACE("cos_i " + std::to_string(cos_i) + " eta " + std::to_string(eta));
    ASSERT_TRUE(std::isfinite(r[i].fresnel));
    EXPECT_NEAR(r[i].fresnel, expected, 2e-5 + 1e-5 * expected);
    const bool tir = (1 - cos_i * cos_i) / (eta * eta) >= 1;
    if (std::abs((1 - cos_i * cos_i) / (eta * eta) - 1) > 1e-5) {
      EXPECT_EQ(r[i].refracted == 1.0f, !tir);
      if (tir) {
        EXPECT_EQ(r[i].fresnel, 1.0f);  // total: exactly 1
      }
    }
    if (r[i].refracted == 1.0f && cos_i < 0.999) {
      EXPECT_NEAR(r[i].snell, 1.0, 1e-4);  // n_i sin_i = n_t sin_t
    }
  }
  // Normal incidence: ((n - 1) / (n + 1))^2 from either side.
  EXPECT_NEAR(fresnel(1.0, 1.5), 0.04, 1e-12);
}

TEST(Optics, TotalInternalReflectionBeginsAtTheCriticalAngle) {
  for (double n : {1.33, 1.5, 2.42}) {
    const double cos_critical = std::sqrt(1 - 1 / (n * n));  // from inside, leaving to air
    const auto r = probe(
        {{float(cos_critical - 1e-3), float(1 / n)}, {float(cos_critical + 1e-3), float(1 / n)}});
    EXPECT_EQ(r[0].fresnel, 1.0f) << "beyond the critical angle, n " << n;
    EXPECT_EQ(r[0].refracted, 0.0f);
    EXPECT_LT(r[1].fresnel, 1.0f) << "inside the critical angle, n " << n;
    EXPECT_EQ(r[1].refracted, 1.0f);
  }
}

}  // namespace
}  // namespace swatchd::compute
