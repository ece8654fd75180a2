// Where a map's light lands: a map from a file is read in the Khronos sample viewer's convention
// (u = 0.5 + atan2(d.z, d.x) / 2pi, v = acos(d.y) / pi), and environment_rotation turns it about
// +Y (90 takes +Z to +X), by turning every lookup, in both integrators. The expected places are
// computed here from the formulas and the scene geometry, not from the shaders.
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

using Vec = std::array<double, 3>;

double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The sample viewer's direction of map coordinates (u, v).
Vec khronos_direction(double u, double v) {
  const double phi = 2 * M_PI * (u - 0.5), theta = M_PI * v;
  return {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
}

// d turned by `degrees` about +Y (right-handed: +Z towards +X).
Vec turned(const Vec& d, double degrees) {
  const double a = degrees * M_PI / 180, c = std::cos(a), s = std::sin(a);
  return {c * d[0] + s * d[2], d[1], -s * d[0] + c * d[2]};
}

// The mirror reflection of the camera ray through the centre of pixel (x, y) (scene.glsl:
// camera at (0, 0, 4), 30 degrees vertical field of view, unit sphere); false on a miss.
bool reflected(int x, int y, int size, Vec& r) {
  const double t = std::tan(15.0 * M_PI / 180.0);
  Vec d{(2.0 * (x + 0.5) / size - 1.0) * t, (1.0 - 2.0 * (y + 0.5) / size) * t, -1.0};
  const double len = std::sqrt(dot(d, d));
  for (double& c : d) c /= len;
  const Vec o{0, 0, 4};
  const double b = dot(o, d), disc = b * b - (dot(o, o) - 1.0);
  if (disc <= 0) return false;
  const double tt = -b - std::sqrt(disc);
  const Vec n{o[0] + tt * d[0], o[1] + tt * d[1], o[2] + tt * d[2]};  // the hit point = normal
  const double k = 2 * dot(d, n);
  r = {d[0] - k * n[0], d[1] - k * n[1], d[2] - k * n[2]};
  return true;
}

// The pixel whose mirror reflection looks closest to `dir`.
std::array<int, 2> pixel_seeing(const Vec& dir, int size) {
  std::array<int, 2> best{-1, -1};
  double best_dot = -2;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      Vec r;
      if (reflected(x, y, size, r) && dot(r, dir) > best_dot) best_dot = dot(r, dir), best = {x, y};
    }
  return best;
}

// The brightest pixel of a linear image (by the sum of r, g, b).
std::array<int, 2> brightest(const compute::LinearImage& img) {
  std::array<int, 2> best{-1, -1};
  float best_v = -1;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = pixel(img, x, y);
      if (p.r + p.g + p.b > best_v) best_v = p.r + p.g + p.b, best = {x, y};
    }
  return best;
}

constexpr int kMapWidth = 256, kMapHeight = 128;

// A black map with one bright texel (or a bright block of `radius` texels around it).
std::shared_ptr<compute::EnvironmentImage> spot_map(int column, int row, int radius = 0) {
  auto img = std::make_shared<compute::EnvironmentImage>();
  img->width = kMapWidth;
  img->height = kMapHeight;
  img->key = "test:orientation:" + std::to_string(column) + "," + std::to_string(row) + "," +
             std::to_string(radius);
  img->rgb.assign(std::size_t(kMapWidth) * kMapHeight * 3, 0.0f);
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = ((column + dx) % kMapWidth + kMapWidth) % kMapWidth, y = row + dy;
      for (int c = 0; c < 3; ++c)
        img->rgb[(std::size_t(y) * kMapWidth + x) * 3 + c] = radius > 0 ? 20.0f : 1000.0f;
    }
  return img;
}

compute::RenderSettings mirror_settings(std::shared_ptr<const compute::EnvironmentImage> map,
                                        double rotation, int size) {
  compute::RenderSettings s;
  s.size = size;
  s.custom_environment = std::move(map);
  s.environment_rotation = rotation;
  s.background.kind = api::Background::Kind::Transparent;
  s.want_display = false;
  s.quality.env_width = kMapWidth;  // level 0 is the map itself
  return s;
}

compute::SwatchJob mirror_job() {
  return {plain_material(1.0f, 1.0f, 0.0f), 1.5};
}

TEST(EnvironmentOrientation, AMirrorBallShowsATexelWhereTheSampleViewersFormulaPutsIt) {
  constexpr int kSize = 192;
  const int row = 48;  // v = 0.377: a little above the horizon
  // u = 0 (-X), 0.5 (+X), 0.625, 0.75 (+Z, towards the camera), 0.875, and one off the axes.
  for (const int column : {0, 128, 160, 192, 224, 100}) {
    SCOPED_TRACE("column " + std::to_string(column));
    const Vec dir = khronos_direction((column + 0.5) / kMapWidth, (row + 0.5) / kMapHeight);
    const auto want = pixel_seeing(dir, kSize);
    const auto r = render_or_die({mirror_job()}, mirror_settings(spot_map(column, row), 0, kSize));
    ASSERT_EQ(r.linear.size(), 1u);
    const auto got = brightest(r.linear[0]);
    EXPECT_LE(std::abs(got[0] - want[0]), 2) << "x: got " << got[0] << ", want " << want[0];
    EXPECT_LE(std::abs(got[1] - want[1]), 2) << "y: got " << got[1] << ", want " << want[1];
  }
  // +X is on the right of the image, -X on the left (the convention, not the old one, where
  // u = 0.5 looked down -Z and sat on the rim).
  const auto right = brightest(
      render_or_die({mirror_job()}, mirror_settings(spot_map(128, row), 0, kSize)).linear[0]);
  EXPECT_GT(right[0], kSize / 2 + kSize / 5);
}

TEST(EnvironmentOrientation, RotationTurnsTheMapAboutPlusY) {
  constexpr int kSize = 192;
  const int column = 192, row = 48;  // +Z, towards the camera, a little above the horizon
  const Vec dir = khronos_direction((column + 0.5) / kMapWidth, (row + 0.5) / kMapHeight);
  for (const double degrees : {90.0, -45.0, 30.5, -120.0}) {
    SCOPED_TRACE("rotation " + std::to_string(degrees));
    const auto want = pixel_seeing(turned(dir, degrees), kSize);
    const auto r =
        render_or_die({mirror_job()}, mirror_settings(spot_map(column, row), degrees, kSize));
    ASSERT_EQ(r.linear.size(), 1u);
    const auto got = brightest(r.linear[0]);
    EXPECT_LE(std::abs(got[0] - want[0]), 2) << "x: got " << got[0] << ", want " << want[0];
    EXPECT_LE(std::abs(got[1] - want[1]), 2) << "y: got " << got[1] << ", want " << want[1];
  }
}

TEST(EnvironmentOrientation, ZeroAnd360DegreesAreTheSameImage) {
  for (const char* env : {"sky", "upload"}) {
    SCOPED_TRACE(env);
    for (const auto integrator : {api::Integrator::SplitSum, api::Integrator::MonteCarlo}) {
      compute::RenderSettings s = mirror_settings(nullptr, 0, 48);
      if (std::string(env) == "upload")
        s.custom_environment = spot_map(100, 40, 6);
      else
        s.environment = env;
      s.quality.integrator = integrator;
      s.quality.samples = 16;
      s.quality.target_error = 0;
      const std::vector<compute::SwatchJob> jobs{{plain_material(0.7f, 0.5f, 0.4f), 1.5}};
      const auto a = render_or_die(jobs, s);
      s.environment_rotation = 360;
      const auto b = render_or_die(jobs, s);
      s.environment_rotation = -360;
      const auto c = render_or_die(jobs, s);
      ASSERT_EQ(a.linear.size(), 1u);
      ASSERT_EQ(b.linear.size(), 1u);
      ASSERT_EQ(c.linear.size(), 1u);
      EXPECT_EQ(a.linear[0].rgba, b.linear[0].rgba);
      EXPECT_EQ(a.linear[0].rgba, c.linear[0].rgba);
    }
  }
}

// The built-in sky's key light is upper left, in front; turned 180 degrees it is upper right.
TEST(EnvironmentOrientation, HalfATurnMovesTheSkysKeyLightFromLeftToRight) {
  constexpr int kSize = 96;
  compute::RenderSettings s = mirror_settings(nullptr, 0, kSize);
  s.environment = "sky";
  const auto left = brightest(render_or_die({mirror_job()}, s).linear[0]);
  s.environment_rotation = 180;
  const auto right = brightest(render_or_die({mirror_job()}, s).linear[0]);
  EXPECT_LT(left[0], kSize / 2 - 4);
  EXPECT_GT(right[0], kSize / 2 + 4);
  EXPECT_LT(left[1], kSize / 2);  // upper, both times
  EXPECT_LT(right[1], kSize / 2);
}

// A turned map equals the map with its columns moved by as much, in every lookup: the
// prefiltered levels and irradiance (split sum, both lighting rungs) and the importance-sampled
// environment of Monte Carlo (whose samples must be turned back into world directions).
TEST(EnvironmentOrientation, AQuarterTurnIsTheMapWithItsColumnsMoved) {
  const auto map = spot_map(100, 40, 6);
  auto moved = std::make_shared<compute::EnvironmentImage>(*map);
  moved->key += ":moved";
  // 90 degrees takes phi to phi - 90: the texel at column x goes to column x - w/4.
  for (int y = 0; y < kMapHeight; ++y)
    for (int x = 0; x < kMapWidth; ++x)
      for (int c = 0; c < 3; ++c)
        moved->rgb[(std::size_t(y) * kMapWidth + x) * 3 + c] =
            map->rgb[(std::size_t(y) * kMapWidth + (x + kMapWidth / 4) % kMapWidth) * 3 + c];
  const std::vector<compute::SwatchJob> jobs{{plain_material(0.8f, 0.0f, 0.5f), 1.5},
                                             {plain_material(0.9f, 1.0f, 0.25f), 1.5}};
  struct Case {
    const char* name;
    api::Integrator integrator;
    api::Lighting lighting;
    double tolerance;  // of the mean absolute difference, relative to the mean; a wrong turn
                       // moves the light and gives ~1
  };
  // The prefiltered levels' GGX samples sit in a frame built from each texel's direction, not
  // turned with it: 0.13% apart at most (measured). Monte Carlo: 1e-5 (the same samples, turned).
  for (const Case& k :
       {Case{"split sum", api::Integrator::SplitSum, api::Lighting::Full, 5e-3},
        Case{"draft", api::Integrator::SplitSum, api::Lighting::Draft, 5e-3},
        Case{"monte carlo", api::Integrator::MonteCarlo, api::Lighting::Full, 1e-3}}) {
    SCOPED_TRACE(k.name);
    compute::RenderSettings s = mirror_settings(map, 90, 48);
    s.quality.integrator = k.integrator;
    s.quality.lighting = k.lighting;
    s.quality.samples = 256;
    s.quality.target_error = 0;
    const auto a = render_or_die(jobs, s);
    s.custom_environment = moved;
    s.environment_rotation = 0;
    const auto b = render_or_die(jobs, s);
    ASSERT_EQ(a.linear.size(), 2u);
    ASSERT_EQ(b.linear.size(), 2u);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      double diff = 0, sum = 0;
      for (std::size_t i = 0; i < a.linear[j].rgba.size(); ++i) {
        diff += std::abs(a.linear[j].rgba[i] - b.linear[j].rgba[i]);
        sum += std::abs(b.linear[j].rgba[i]);
      }
      EXPECT_GT(sum, 0);
      EXPECT_LT(diff / sum, k.tolerance) << "job " << j;
      std::printf("%s, job %zu: mean |difference| / mean = %.5f\n", k.name, j, diff / sum);
    }
  }
}

}  // namespace
}  // namespace swatchd::test
