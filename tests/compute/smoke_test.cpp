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

// compute/split_sum.cpp shades a chunk of 8 or more swatches of one variant by segment class
// (three dispatches), a smaller one as Edge segments alone (one): the same pixels either way,
// bit for bit, display and linear, so that batching never changes an answer.
TEST(Renderer, ABatchShadedBySegmentClassIsEachSwatchShadedAlone) {
  compute::RenderSettings s;
  s.size = 48;
  s.want_linear = true;
  std::vector<compute::SwatchJob> jobs;
  for (int i = 0; i < 8; ++i)
    jobs.push_back(
        {plain_material(0.2f + 0.1f * float(i), float(i % 2), 0.14f * float(i)), 1.0 + 0.25 * i});
  const auto batch = render_or_die(jobs, s);
  ASSERT_EQ(batch.display.size(), jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto alone = render_or_die({jobs[i]}, s);
    ASSERT_EQ(alone.display.size(), 1u);
    // Both add the tone-map pass (linear asked for too).
    EXPECT_EQ(batch.dispatches, alone.dispatches + 2)
        << "8 swatches: Outside, Inside and Edge segments; one swatch: Edge alone";
    EXPECT_EQ(alone.display[0].rgba, batch.display[i].rgba) << "swatch " << i;
    EXPECT_EQ(alone.linear[0].rgba, batch.linear[i].rgba) << "swatch " << i;
  }
}

}  // namespace swatchd::test
