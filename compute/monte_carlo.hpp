// The Monte Carlo integrator (swatch_mc.comp): progressive accumulation in rounds of bounded
// dispatches (batch_plan.hpp's sample schedule) until the sample budget is spent or, with a
// target error, the estimated standard error is below it; then the linear image is resolved
// on the host from the batch means.
#pragma once

#include <vector>

#include "api/error.hpp"
#include "compute/batch_buffers.hpp"

namespace swatchd::compute {

api::Status render_monte_carlo(Device& device, const RenderSettings& settings,
                               const BatchTables& tables, std::vector<Chunk>& chunks,
                               RenderResult& result);

}  // namespace swatchd::compute
