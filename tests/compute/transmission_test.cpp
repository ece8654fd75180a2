// Light through the sphere (KHR_materials_transmission, _volume, _dispersion), checked against
// optics computed here, independently of the shaders: the white furnace with its truncation bound,
// a ball lens imaging the test pattern (inverted at ior 1.5, undistorted at ior 1), Beer-Lambert at
// the centre, and the order of the colour fringes of a dispersive ball.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

using compute::SwatchJob;

api::Material glass(float roughness, bool volume) {
  api::Material m = plain_material(1.0f, 0.0f, roughness);
  m.transmission = 1.0f;
  if (volume) {
    m.volume = true;
    m.thickness = 1.0f;
  }
  return m;
}

// A black environment (only the backdrop plane lights anything), as a custom map.
std::shared_ptr<const compute::EnvironmentImage> black_environment() {
  auto env = std::make_shared<compute::EnvironmentImage>();
  env->width = 64;
  env->height = 32;
  env->rgb.assign(std::size_t(64) * 32 * 3, 0.0f);
  env->key = "test:black";
  return env;
}

compute::RenderSettings pattern_settings(int size) {
  compute::RenderSettings s;
  s.size = size;
  s.environment = "test:black";
  s.custom_environment = black_environment();
  s.background.kind = api::Background::Kind::Pattern;
  s.want_display = false;
  return s;
}

// ---- the furnace ------------------------------------------------------------------------

// Under uniform white light a clear ball is invisible, up to the energy still inside after the
// last traced chord: at most max_R (1 - R) R^n = n^n / (n + 1)^(n + 1) of what entered.
double truncation_bound(int bounces) {
  const double n = bounces;
  return std::pow(n / (n + 1), n) / (n + 1);
}

struct FurnaceCase {
  double ior;
  float roughness;
  bool volume;
};

class TransmissionFurnace : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(TransmissionFurnace, ClearBallIsInvisibleUpToTheTruncatedBounces) {
  const FurnaceCase c = GetParam();
  compute::RenderSettings s = furnace_settings(48, api::Model::Physical);
  s.quality.bounces = 64;
  s.quality.transmission_samples = 8;
  s.want_truncation = true;
  SCOPED_TRACE("ior " + std::to_string(c.ior) + " roughness " + std::to_string(c.roughness) +
               (c.volume ? " solid" : " thin-walled"));
  auto r = render_or_die({SwatchJob{glass(c.roughness, c.volume), c.ior}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  ASSERT_EQ(r.truncation.size(), 1u);
  const auto& img = r.linear[0];
  double worst = 0, worst_truncation = 0;
  int covered = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba p = pixel(img, x, y);
      if (p.a < 1.0f) continue;  // silhouette pixels blend with the matte
      ++covered;
      const double lost = r.truncation[0][std::size_t(y) * img.width + x];
      worst_truncation = std::max(worst_truncation, lost);
      for (float v : {p.r, p.g, p.b}) {
        ASSERT_TRUE(std::isfinite(v));
        worst = std::max(worst, std::abs(double(v) - 1.0));
        // What is missing is exactly what the truncation left inside: energy is neither created
        // nor lost anywhere else. 2e-3: the lookup table's interpolation of the outer
        // reflection (physics_test's opaque furnace holds 1e-4 at the table's grid points).
        EXPECT_NEAR(v + lost, 1.0, 2e-3) << "pixel " << x << "," << y << " truncated " << lost;
      }
    }
  EXPECT_GT(covered, 1000);
  // The energy left out, stated: a smooth ball repeats one Fresnel R at every chord, so at most
  // max_R (1 - R) R^n = n^n / (n + 1)^(n + 1) (0.57% at 64 chords) of what entered stays inside.
  // A rough ball traps more, by total internal reflection at tilted microfacets (the light
  // random-walks towards grazing chords). Worst pixel measured on lavapipe, 8 paths per pixel:
  // at 24 / 32 / 64 / 128 chords, ior 1.5: 0.12 / 0.006 / 0 / 0; ior 2.42: 0.31 / 0.22 / 0.10 /
  // 0.0001. Hence the presets' 16 (draft) to 128 (reference) chords, and truncation_max.
  const double smooth_bound = truncation_bound(s.quality.bounces);
  if (c.roughness == 0.0f)
    EXPECT_LE(worst_truncation, smooth_bound + 1e-6);
  else
    EXPECT_LE(worst_truncation, c.ior > 2 ? 0.15 : 0.01);
  EXPECT_NEAR(r.truncation_max[0], worst_truncation, 0.05);  // silhouette pixels may exceed
  std::printf(
      "[ furnace ] ior %.2f roughness %.1f %s: worst |1 - pixel| %.4f, worst truncation %.4f"
      " (smooth bound %.4f)\n",
      c.ior, c.roughness, c.volume ? "solid" : "thin", worst, worst_truncation, smooth_bound);
}

INSTANTIATE_TEST_SUITE_P(
    Clear, TransmissionFurnace,
    ::testing::Values(FurnaceCase{1.0, 0.0f, true}, FurnaceCase{1.33, 0.0f, true},
                      FurnaceCase{1.5, 0.0f, true}, FurnaceCase{2.42, 0.0f, true},
                      FurnaceCase{1.0, 0.5f, true}, FurnaceCase{1.33, 0.5f, true},
                      FurnaceCase{1.5, 0.5f, true}, FurnaceCase{2.42, 0.5f, true},
                      FurnaceCase{1.5, 0.0f, false}, FurnaceCase{1.5, 0.5f, false}));

TEST(TransmissionFurnace, MonteCarloClearBallIsInvisible) {
  compute::RenderSettings s = furnace_settings(32, api::Model::Physical);
  s.quality.integrator = api::Integrator::MonteCarlo;
  s.quality.samples = 256;  // 4 batches: a standard error
  s.quality.bounces = 128;  // at ior 1.5 nothing measurable is left inside (see above)
  for (float roughness : {0.0f, 0.5f}) {
    auto r = render_or_die({SwatchJob{glass(roughness, true), 1.5}}, s);
    ASSERT_EQ(r.linear.size(), 1u);
    double worst = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const Rgba p = pixel(r.linear[0], x, y);
        if (p.a < 0.999f) continue;  // jittered samples at the rim miss the sphere
        worst = std::max(worst, std::abs(double(p.g) - 1.0));
      }
    // Plus the Monte Carlo noise of the outer reflection: 4 standard errors of the worst pixel.
    EXPECT_LE(worst, truncation_bound(128) + 2e-3 + 4 * r.std_error_max)
        << "roughness " << roughness << ", standard error " << r.std_error_max;
  }
}

// ---- geometry: the ball lens ------------------------------------------------------------

struct Vec {
  double x, y, z;
};
Vec operator+(Vec a, Vec b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
Vec operator*(double s, Vec a) {
  return {s * a.x, s * a.y, s * a.z};
}
double dot(Vec a, Vec b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
Vec unit(Vec a) {
  return (1.0 / std::sqrt(dot(a, a))) * a;
}

// Snell refraction of unit d at unit normal n (dot(d, n) < 0), eta = n_i / n_t.
std::optional<Vec> refract(Vec d, Vec n, double eta) {
  const double c = -dot(d, n);
  const double k = 1 - eta * eta * (1 - c * c);
  if (k < 0) return std::nullopt;
  return unit(eta * d + (eta * c - std::sqrt(k)) * n);
}

// Where the primary path of pixel (x, y) (in, one chord, out; no internal reflection) meets the
// backdrop plane z = -3, for a solid ball of index ior; nullopt if the pixel misses the ball or
// the ray leaves away from the plane.
std::optional<Vec> lens_hit(double x, double y, int size, double ior) {
  const double t = std::tan(15.0 * M_PI / 180.0);
  Vec d = unit({(2.0 * x / size - 1.0) * t, (1.0 - 2.0 * y / size) * t, -1.0});
  const Vec o{0, 0, 4};
  const double b = dot(o, d), c = dot(o, o) - 1, disc = b * b - c;
  if (disc <= 0) return std::nullopt;
  const Vec p = o + (-b - std::sqrt(disc)) * d;
  auto in = refract(d, p, 1.0 / ior);
  if (!in) return std::nullopt;
  const Vec q = p + (-2.0 * dot(p, *in)) * *in;
  auto out = refract(*in, -1.0 * q, ior);
  if (!out || out->z >= -1e-9) return std::nullopt;
  return q + ((-3.0 - q.z) / out->z) * *out;
}

// The pattern backdrop (scene.glsl) at a plane point: 0.5-unit checker squares, the tinted ones
// where floor(x/0.5) + floor(y/0.5) is odd. Returns the quadrant of a tinted square (0 red
// top-left, 1 green top-right, 2 blue bottom-left, 3 yellow bottom-right), -1 for a dark
// square, nullopt within `margin` of an edge (where point samples of two renderers may differ).
std::optional<int> pattern_square(Vec hit, double margin) {
  const double qx = hit.x / 0.5, qy = hit.y / 0.5;
  const double fx = qx - std::floor(qx), fy = qy - std::floor(qy);
  if (std::min({fx, 1 - fx, fy, 1 - fy}) < margin / 0.5) return std::nullopt;
  if (std::abs(hit.x) < margin || std::abs(hit.y) < margin) return std::nullopt;
  if ((int(std::floor(qx)) + int(std::floor(qy))) % 2 == 0) return -1;
  return (hit.y >= 0 ? 0 : 2) + (hit.x < 0 ? 0 : 1);
}

// A tinted square's quadrant, or -1 (dark square or near an edge).
int pattern_quadrant(Vec hit, double margin) {
  return pattern_square(hit, margin).value_or(-1);
}

// The quadrant a rendered colour belongs to (by its dominant channels), -1 if dark.
int colour_quadrant(const Rgba& p) {
  const float m = std::max({p.r, p.g, p.b});
  if (m < 0.05f) return -1;
  if (p.b == m) return 2;
  if (p.g == m) return p.r > 0.6f * m ? 3 : 1;
  return p.g > 0.6f * m ? 3 : 0;
}

TEST(BallLens, InvertsThePatternAtIor15) {
  const int size = 128;
  compute::RenderSettings s = pattern_settings(size);
  auto r = render_or_die({SwatchJob{glass(0.0f, true), 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  int checked = 0, inverted = 0;
  // Inside N.V = 0.5 the direct path (in, across, out) carries (1 - R)^2 > 0.9 of the light;
  // towards the rim the internal reflections, which lens_hit does not follow, take over.
  for (int y = 0; y < size; y += 3)
    for (int x = 0; x < size; x += 3) {
      if (pixel_mu(x, y, size) < 0.5) continue;
      auto hit = lens_hit(x + 0.5, y + 0.5, size, 1.5);
      if (!hit) continue;
      const int expected = pattern_quadrant(*hit, 0.08);
      if (expected < 0) continue;
      const int got = colour_quadrant(pixel(r.linear[0], x, y));
      EXPECT_EQ(got, expected) << "pixel " << x << "," << y;
      ++checked;
      // Inverted: the pixel's own quadrant (from the image centre) is the opposite one.
      const int own = (y < size / 2 ? 0 : 2) + (x < size / 2 ? 0 : 1);
      if (own == 3 - expected) ++inverted;
    }
  EXPECT_GT(checked, 100);
  // A ball lens (focal length n R / (2 (n - 1)) = 1.5) forms a real, inverted image of a plane
  // 3 units behind its centre: most of the pixels see the opposite quadrant.
  EXPECT_GT(inverted, checked * 8 / 10);
}

// The backdrop alone, as scene.glsl defines it, along a ray (point-sampled, away from edges).
std::optional<std::array<double, 3>> pattern_radiance(Vec hit, double margin) {
  static const std::array<double, 3> tints[4] = {
      {0.80, 0.10, 0.08}, {0.10, 0.60, 0.12}, {0.08, 0.16, 0.80}, {0.85, 0.72, 0.08}};
  const auto square = pattern_square(hit, margin);
  if (!square) return std::nullopt;
  if (*square < 0) return std::array<double, 3>{0.02, 0.02, 0.02};
  return tints[*square];
}

TEST(BallLens, Ior1MatchesTheBackgroundOnlyImage) {
  // Under a black environment an ior-1 ball shows the backdrop along the straight ray, times
  // what its outer (Schlick, f0 = 0) reflection leaves: 1 - B(N.V) >= 1 - 0.3^5 at N.V >= 0.7.
  const int size = 80;
  auto r = render_or_die({SwatchJob{glass(0.0f, true), 1.0}}, pattern_settings(size));
  ASSERT_EQ(r.linear.size(), 1u);
  int compared = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (pixel_mu(x, y, size) < 0.7) continue;
      auto hit = lens_hit(x + 0.5, y + 0.5, size, 1.0);
      ASSERT_TRUE(hit.has_value());
      auto expected = pattern_radiance(*hit, 0.02);
      if (!expected) continue;
      const Rgba p = pixel(r.linear[0], x, y);
      const float got[3] = {p.r, p.g, p.b};
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(got[i], (*expected)[i], 0.0025 * (*expected)[i] + 1e-4)
            << x << "," << y << " ch " << i << " N.V " << pixel_mu(x, y, size) << " ratio "
            << got[i] / (*expected)[i];
      ++compared;
    }
  EXPECT_GT(compared, 500);
}

// ---- Beer-Lambert -------------------------------------------------------------------------

// At the image centre the path runs along the diameter: chord 2 each way. Under uniform white
// light (physical model, roughness 0): centre = f0 + (1 - f0) (1 - R) tau (1 - (R tau)^n) /
// (1 - R tau), tau = c^(2 / d), R the exact normal-incidence Fresnel = f0 (both interfaces).
TEST(BeerLambert, CentreTransmittanceMatchesTheDiameterPath) {
  const int size = 65;  // odd: the centre pixel's ray is the axis
  compute::RenderSettings s = furnace_settings(size, api::Model::Physical);
  s.quality.bounces = 16;
  const std::array<float, 3> colour{0.8f, 0.5f, 0.2f};
  for (double distance : {0.5, 2.0, 1e-3, 1e6}) {
    for (double ior : {1.0, 1.5, 2.42}) {
      api::Material m = glass(0.0f, true);
      m.attenuation_color = colour;
      m.attenuation_distance = distance;
      auto r = render_or_die({SwatchJob{m, ior}}, s);
      ASSERT_EQ(r.linear.size(), 1u);
      const Rgba p = pixel(r.linear[0], size / 2, size / 2);
      const double f0 = std::pow((ior - 1) / (ior + 1), 2);
      const float got[3] = {p.r, p.g, p.b};
      for (int i = 0; i < 3; ++i) {
        const double tau = std::pow(double(colour[i]), 2.0 / distance);
        const double rt = f0 * tau;
        const double through = (1 - f0) * tau * (1 - std::pow(rt, 16)) / (1 - rt);
        const double expected = f0 + (1 - f0) * through;
        EXPECT_NEAR(got[i], expected, 2e-3 + 1e-3 * expected)
            << "distance " << distance << " ior " << ior << " channel " << i;
      }
    }
  }
}

TEST(BeerLambert, Ior1CentreIsColourToTheTwoOverDistance) {
  const int size = 65;
  compute::RenderSettings s = furnace_settings(size, api::Model::Physical);
  api::Material m = glass(0.0f, true);
  m.attenuation_color = {0.9f, 0.6f, 0.3f};
  m.attenuation_distance = 1.5;
  auto r = render_or_die({SwatchJob{m, 1.0}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  const Rgba p = pixel(r.linear[0], size / 2, size / 2);
  EXPECT_NEAR(p.r, std::pow(0.9, 2 / 1.5), 1e-3);
  EXPECT_NEAR(p.g, std::pow(0.6, 2 / 1.5), 1e-3);
  EXPECT_NEAR(p.b, std::pow(0.3, 2 / 1.5), 1e-3);
}

TEST(BeerLambert, ExtremeAttenuationStaysFinite) {
  compute::RenderSettings s = furnace_settings(32, api::Model::Physical);
  for (double distance : {1e-30, 1e-8, 1e30}) {
    for (float c : {0.0f, 1e-30f, 1.0f}) {
      api::Material m = glass(0.3f, true);
      m.attenuation_color = {c, c, c};
      m.attenuation_distance = distance;
      auto r = render_or_die({SwatchJob{m, 1.5}}, s);
      ASSERT_EQ(r.linear.size(), 1u);
      for (float v : r.linear[0].rgba) {
        ASSERT_TRUE(std::isfinite(v)) << distance << " " << c;
        ASSERT_GE(v, 0.0f);
      }
    }
  }
}

TEST(TransmissionExtremes, EveryIorAndRoughnessStaysFiniteAndBounded) {
  // The extremes of the mission: ior 1, 1 + 1e-7, 1e8, FLT_MAX; roughness 0, 1e-6, 1; solid,
  // thin, dispersive; both integrators. Under `white` nothing may exceed 1 (plus the table's
  // interpolation) or go negative or non-finite.
  const float big = std::numeric_limits<float>::max();
  for (api::Integrator integrator : {api::Integrator::SplitSum, api::Integrator::MonteCarlo}) {
    compute::RenderSettings s = furnace_settings(24, api::Model::Physical);
    s.quality.integrator = integrator;
    s.quality.samples = 256;
    std::vector<SwatchJob> jobs;
    for (double ior : {1.0, 1.0 + 1e-7, 1e8, double(big)})
      for (float roughness : {0.0f, 1e-6f, 1.0f})
        for (int kind = 0; kind < 3; ++kind) {
          api::Material m = glass(roughness, kind != 1);
          if (kind == 2) m.dispersion = 20.0f;
          jobs.push_back({m, ior});
        }
    auto r = render_or_die(jobs, s);
    ASSERT_EQ(r.linear.size(), jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      // Monte Carlo at 256 samples is noisy (a rough f0 ~ 1 lobe reaches 1.16 at 64 samples,
      // with or without transmission); its spectral weights (one wavelength per sample, mapped
      // to Rec.709 with lobes up to ~2.5) more so. Split sum is exact.
      const bool dispersive = j % 3 == 2;
      const float bound = integrator == api::Integrator::SplitSum ? 1.002f
                          : dispersive                            ? 1.5f
                                                                  : 1.1f;
      expect_finite_within(r.linear[j], bound,
                           "job " + std::to_string(j) + " ior " + std::to_string(jobs[j].ior) +
                               " roughness " + std::to_string(jobs[j].material.roughness));
    }
  }
}

// ---- dispersion ---------------------------------------------------------------------------

TEST(Dispersion, NoneGivesNoColourFringes) {
  // A white ball in front of the grey checker under a grey environment: without dispersion
  // every pixel is grey.
  compute::RenderSettings s;
  s.size = 64;
  s.environment = "white";
  s.want_display = false;
  auto r = render_or_die({SwatchJob{glass(0.0f, true), 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  for (int i = 0; i < 64 * 64; ++i) {
    const float* p = &r.linear[0].rgba[std::size_t(i) * 4];
    ASSERT_NEAR(p[0], p[1], 1e-5f);
    ASSERT_NEAR(p[1], p[2], 1e-5f);
  }
}

TEST(Dispersion, SeparatesRedAndBlueEdgesAsTheOpticsPredict) {
  // Split sum: the spec's three indices ior -/+ (ior - 1) 0.025 dispersion for R and B. Each
  // channel must show the checker square its own index sends the ray to.
  const int size = 128;
  const double ior = 1.5, dispersion = 8.0;
  const double h = (ior - 1) * 0.025 * dispersion;
  compute::RenderSettings s;
  s.size = size;
  s.environment = "test:black";
  s.custom_environment = black_environment();
  s.want_display = false;
  api::Material m = glass(0.0f, true);
  m.dispersion = float(dispersion);
  auto r = render_or_die({SwatchJob{m, ior}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  int checked = 0, differing = 0;
  for (int y = 0; y < size; y += 2)
    for (int x = 0; x < size; x += 2) {
      if (pixel_mu(x, y, size) < 0.5) continue;  // the direct path dominates (see BallLens)
      auto red = lens_hit(x + 0.5, y + 0.5, size, ior - h);
      auto blue = lens_hit(x + 0.5, y + 0.5, size, ior + h);
      if (!red || !blue) continue;
      auto light = [](Vec hit) {  // the checker: light where floor(x/0.5)+floor(y/0.5) is odd
        const double qx = hit.x / 0.5, qy = hit.y / 0.5;
        const double fx = qx - std::floor(qx), fy = qy - std::floor(qy);
        if (std::min({fx, 1 - fx, fy, 1 - fy}) < 0.15) return -1;
        return (int(std::floor(qx)) + int(std::floor(qy))) % 2 != 0 ? 1 : 0;
      };
      const int lr = light(*red), lb = light(*blue);
      if (lr < 0 || lb < 0) continue;
      const Rgba p = pixel(r.linear[0], x, y);
      // Light squares are 0.42, dark 0.18 (times the two interfaces' ~0.92).
      EXPECT_EQ(p.r > 0.27f, lr == 1) << "red at " << x << "," << y;
      EXPECT_EQ(p.b > 0.27f, lb == 1) << "blue at " << x << "," << y;
      ++checked;
      if (lr != lb) ++differing;
    }
  EXPECT_GT(checked, 200);
  EXPECT_GT(differing, 20);  // the fringes exist, and each channel's is where its index puts it
}

TEST(Dispersion, SpectralMonteCarloSeparatesRedFromBlue) {
  // Monte Carlo traces wavelengths; a strongly dispersive ball in front of the checker must
  // show colour where the red and blue paths land on different squares, and none without it.
  const int size = 48;
  compute::RenderSettings s;
  s.size = size;
  s.environment = "test:black";
  s.custom_environment = black_environment();
  s.want_display = false;
  s.quality.integrator = api::Integrator::MonteCarlo;
  s.quality.samples = 256;
  api::Material m = glass(0.0f, true);
  m.dispersion = 8.0f;
  auto r = render_or_die({SwatchJob{m, 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  double chroma = 0;
  for (int i = 0; i < size * size; ++i) {
    const float* p = &r.linear[0].rgba[std::size_t(i) * 4];
    chroma = std::max(chroma, double(std::abs(p[0] - p[2])));
  }
  EXPECT_GT(chroma, 0.05);
}

}  // namespace
}  // namespace swatchd::test
