// The worker's warm-up size (server/worker_main.hpp, kFirstVariantSize) is large enough that a
// classified split-sum plan has all three segment classes (a 16 x 16 swatch, the smallest size,
// has Edge segments only). The warm-up itself is one swatch, which compute/split_sum.cpp shades
// as Edge segments alone (a chunk under kClassesFrom): only its Edge pipeline is compiled.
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
