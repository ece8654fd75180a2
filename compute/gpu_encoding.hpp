// How request values become shader values: a job's material as the GpuMaterial the kernels
// read (finite, clamped, with the IOR's derived terms in double), and the background and
// tone-map codes of the push constants.
#pragma once

#include <array>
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

// The turn about +Y from world directions to the stored map's frame, as (cos, sin, 0, 0) for
// environment.glsl's env_frame(): minus environment_rotation, plus 90 degrees for a map read
// from a file (uploaded or --env-dir), whose texels are in the Khronos sample viewer's
// convention, a quarter turn from the built-ins' (compute/shaders/equirect.glsl). Multiples of
// 90 degrees are exact (0 and 360 give (1, 0): the built-ins' lookups are unchanged).
std::array<float, 4> environment_frame(const RenderSettings& settings);

}  // namespace swatchd::compute
