// What a render will cost, before it runs: pixels x samples x per-feature factors, in
// milliseconds of one worker on the machine the constants were measured on (the command that
// measured them is beside them in cost_model.cpp). The scheduler admits, orders and batches by
// it (server/scheduler.hpp); it is an estimate for admission, not a promise.
#pragma once

#include "compute/renderer.hpp"

namespace swatchd::server {

struct CostEstimate {
  double ms = 0;                 // the whole batch
  double megapixel_samples = 0;  // pixels x samples, in millions (what the constants scale)
};

CostEstimate estimate_cost(const compute::RenderBatch& batch);

}  // namespace swatchd::server
