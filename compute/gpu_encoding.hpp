// How request values become shader values: a job's material as the GpuMaterial the kernels
// read (finite, clamped, with the IOR's derived terms in double), and the background and
// tone-map codes of the push constants.
#pragma once

#include <cstdint>

#include "compute/gpu_types.hpp"
#include "compute/renderer.hpp"

namespace swatchd::compute {

GpuMaterial to_gpu(const SwatchJob& job);

// scene.glsl's background codes: 0 checker, 1 environment, 2 matte (transparent or a colour,
// composited after tone mapping), 3 pattern.
std::int32_t background_code(const api::Background& background);

// tonemap.comp's codes.
std::int32_t tonemap_code(api::Tonemap tonemap);
std::int32_t matte_code(const api::Background& background);

}  // namespace swatchd::compute
