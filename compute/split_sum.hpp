// The split-sum integrator (swatch.comp): one dispatch per chunk, writing each chunk's linear
// pixels (or, for a chunk without a linear buffer, its display pixels: no tone-map pass) and,
// per pixel, the radiance a white furnace would lose to truncated interior bounces.
#pragma once

#include <vector>

#include "api/error.hpp"
#include "compute/batch_buffers.hpp"

namespace swatchd::compute {

api::Status render_split_sum(Device& device, const RenderSettings& settings,
                             const BatchTables& tables, std::vector<Chunk>& chunks,
                             RenderResult& result);

}  // namespace swatchd::compute
