// The split-sum integrator (swatch.comp): one dispatch per chunk and class of segments
// (batch_plan.hpp), writing each chunk's linear pixels (or, for a chunk without a linear buffer,
// its display pixels: no tone-map pass) and, per pixel, the radiance a white furnace would lose
// to truncated interior bounces.
#pragma once

#include <vector>

#include "api/error.hpp"
#include "compute/batch_buffers.hpp"

namespace swatchd::compute {

// Whether the chunk's kernel can read the environment from an EnvironmentTables table (its
// ENV_TABLE variant): analytic coverage (aa 1), and no feature that moves the shading normal
// or the reflection (a normal map, a clear coat normal map, anisotropy).
bool reads_environment_table(const RenderSettings& settings, const ChunkSpan& chunk);

// `tables.env_table`, if set, is the table of the batch's environment, size and turn.
api::Status render_split_sum(Device& device, const RenderSettings& settings,
                             const BatchTables& tables, std::vector<Chunk>& chunks,
                             RenderResult& result);

}  // namespace swatchd::compute
