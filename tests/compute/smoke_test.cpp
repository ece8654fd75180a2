#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {

TEST(Renderer, RendersAFiniteSwatchOnLavapipe) {
  compute::RenderSettings s;
  s.size = 64;
  auto r = render_or_die({{plain_material(0.8f, 0, 0.5f), 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  ASSERT_EQ(r.display.size(), 1u);
  for (float v : r.linear[0].rgba) ASSERT_TRUE(std::isfinite(v));
  const auto c = pixel(r.linear[0], 32, 32);
  EXPECT_GT(c.r, 0.01f);
  std::printf("centre %f %f %f %f, device %s\n", c.r, c.g, c.b, c.a,
              shared_renderer().device_info().device_name.c_str());
}

}  // namespace swatchd::test
