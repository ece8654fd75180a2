// A renderer shared by the compute tests (creating a Vulkan device per test would dominate the
// run time), plus the scene geometry recomputed independently of the shaders.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "compute/renderer.hpp"

namespace swatchd::test {

inline compute::Renderer& shared_renderer() {
  static std::unique_ptr<compute::Renderer> renderer = [] {
    auto r = compute::create_vulkan_renderer({});
    if (!r) {
      ADD_FAILURE() << "no Vulkan renderer (deploy/install-deps.sh installs lavapipe): "
                    << r.error().detail;
      std::abort();
    }
    return std::move(*r);
  }();
  return *renderer;
}

inline api::Material plain_material(float base, float metallic, float roughness) {
  api::Material m;
  m.index = 0;
  m.base_color = {base, base, base, 1};
  m.metallic = metallic;
  m.roughness = roughness;
  return m;
}

// The swatch scene per docs/rendering.md: camera at (0,0,4), vertical fov 30 degrees, unit sphere.
// Returns N.V at the centre of pixel (x, y), or a negative value if the pixel centre misses.
inline double pixel_mu(int x, int y, int size) {
  const double t = std::tan(15.0 * M_PI / 180.0);
  double dx = (2.0 * (x + 0.5) / size - 1.0) * t, dy = (1.0 - 2.0 * (y + 0.5) / size) * t,
         dz = -1.0;
  const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
  dx /= len, dy /= len, dz /= len;
  const double oz = 4.0;
  const double b = oz * dz, c = oz * oz - 1.0, disc = b * b - c;
  if (disc <= 0) return -1;
  const double tt = -b - std::sqrt(disc);
  const double px = tt * dx, py = tt * dy, pz = oz + tt * dz;
  return -(px * dx + py * dy + pz * dz);
}

// The white furnace (uniform radiance 1), transparent background (alpha = coverage), linear out.
inline compute::RenderSettings furnace_settings(int size, api::Model model) {
  compute::RenderSettings s;
  s.size = size;
  s.model = model;
  s.environment = "white";
  s.background.kind = api::Background::Kind::Transparent;
  s.want_display = false;
  return s;
}

struct Rgba {
  float r, g, b, a;
};
inline Rgba pixel(const compute::LinearImage& img, int x, int y) {
  const float* p = &img.rgba[(std::size_t(y) * img.width + x) * 4];
  return {p[0], p[1], p[2], p[3]};
}

// Every value of a linear image finite, >= 0 and <= hi (one failure reported per image).
inline void expect_finite_within(const compute::LinearImage& img, float hi,
                                 const std::string& what) {
  for (float v : img.rgba) {
    if (std::isfinite(v) && v >= 0.0f && v <= hi) continue;
    ADD_FAILURE() << what << ": value " << v << " is not finite in [0, " << hi << "]";
    return;
  }
}

// SWATCHD_TEST_DUMP=DIR: write each rendered linear image as DIR/<name>_<i>.pfm (for looking at
// a failing render; the tests never need it).
inline void dump_linear(const compute::RenderResult& r, const std::string& name) {
  const char* dir = std::getenv("SWATCHD_TEST_DUMP");
  if (!dir) return;
  for (std::size_t i = 0; i < r.linear.size(); ++i) {
    const auto& img = r.linear[i];
    std::string path = std::string(dir) + "/" + name + "_" + std::to_string(i) + ".pfm";
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fprintf(f, "PF\n%d %d\n-1.0\n", img.width, img.height);
      for (int y = img.height - 1; y >= 0; --y)
        for (int x = 0; x < img.width; ++x)
          std::fwrite(&img.rgba[(std::size_t(y) * img.width + x) * 4], sizeof(float), 3, f);
      std::fclose(f);
    }
  }
}

inline compute::RenderResult render_or_die(const std::vector<compute::SwatchJob>& jobs,
                                           compute::RenderSettings settings) {
  compute::RenderBatch batch{jobs, settings};
  auto r = shared_renderer().render(batch);
  if (r) dump_linear(*r, ::testing::UnitTest::GetInstance()->current_test_info()->name());
  if (!r) {
    ADD_FAILURE() << r.error().detail;
    return {};
  }
  return std::move(*r);
}

}  // namespace swatchd::test
