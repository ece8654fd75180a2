// The Monte Carlo integrator (swatch_mc.comp): progressive accumulation in rounds of bounded
// dispatches (batch_plan.hpp's sample schedule) until the sample budget is spent or, with a
// target error, the estimated standard error is below it; then the linear image is resolved
// on the host from the batch means. A round that would end past `deadline` is not started: the
// render stops with DeadlineExceeded, at most one round's time before the deadline.
#pragma once

#include <chrono>
#include <vector>

#include "api/error.hpp"
#include "compute/batch_buffers.hpp"

namespace swatchd::compute {

api::Status render_monte_carlo(Device& device, const RenderSettings& settings,
                               const BatchTables& tables, std::vector<Chunk>& chunks,
                               std::chrono::steady_clock::time_point deadline,
                               RenderResult& result);

}  // namespace swatchd::compute
