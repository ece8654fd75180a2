// The worker's warm-up render (server/worker_main.hpp, render_first_variant) is large enough that
// its split-sum plan has all three segment classes, so each class's pipeline is compiled before
// the first request (a 16 x 16 swatch, the smallest size, has Edge segments only).
#include <gtest/gtest.h>

#include <set>

#include "compute/batch_plan.hpp"
#include "server/worker_main.hpp"

namespace {

using swatchd::compute::SegmentClass;

std::set<SegmentClass> classes_at(int size) {
  std::set<SegmentClass> out;
  for (const auto& run : swatchd::compute::plan_segments(size, 8, 8, true).runs)
    if (run.count > 0) out.insert(run.kind);
  return out;
}

TEST(WorkerWarmup, TheFirstVariantsSizeHasEverySegmentClass) {
  EXPECT_EQ(
      classes_at(swatchd::server::kFirstVariantSize),
      (std::set<SegmentClass>{SegmentClass::Edge, SegmentClass::Outside, SegmentClass::Inside}));
  EXPECT_LT(classes_at(16).size(), 3u) << "why the smallest size is not the warm-up";
}

}  // namespace
