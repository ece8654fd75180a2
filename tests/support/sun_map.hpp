// The sampling tests' hard case, shared by tests/compute/quality_test.cpp and
// tests/bench/bench_quality.cpp (`--env sun`): a 128 x 64 map with a small, very bright sun
// (3 x 3 texels of radiance 300) over a dim sky gradient.
#pragma once

#include <memory>

#include "compute/renderer.hpp"

namespace swatchd::test {

inline std::shared_ptr<compute::EnvironmentImage> sun_map() {
  auto env = std::make_shared<compute::EnvironmentImage>();
  env->width = 128, env->height = 64, env->key = "test:sun-and-sky";
  env->rgb.assign(128 * 64 * 3, 0.0f);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x)
      for (int c = 0; c < 3; ++c)
        env->rgb[(y * 128 + x) * 3 + c] =
            0.2f + 0.6f * float(64 - y) / 64.0f * (c == 2 ? 1.0f : 0.6f);
  for (int y = 20; y < 23; ++y)
    for (int x = 40; x < 43; ++x)
      for (int c = 0; c < 3; ++c) env->rgb[(y * 128 + x) * 3 + c] = 300.0f;
  return env;
}

}  // namespace swatchd::test
