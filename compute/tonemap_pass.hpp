// The display pass (tonemap.comp): each chunk's linear pixels tone-mapped, a matte background
// composited and sRGB-encoded to RGBA8 in the chunk's display buffer.
#pragma once

#include <vector>

#include "api/error.hpp"
#include "compute/batch_buffers.hpp"

namespace swatchd::compute {

api::Status run_tonemap(Device& device, const RenderSettings& settings,
                        const std::vector<Chunk>& chunks, RenderResult& result);

}  // namespace swatchd::compute
