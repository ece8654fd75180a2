// Fault injection for the worker-process tests: SWATCHD_FAULT=device|alloc|shader (a comma list)
// makes Vulkan device creation, buffer allocation or shader compilation fail, so the worker
// pool's handling of each can be tested against the real renderer; `slow` makes a worker wait
// kSlowRenderMs before each render, so a test can act while a render is in flight (kill its
// replica). Unset (production), nothing is ever injected. `alloc`, `shader` and `slow` fire only
// once arm_render_faults() has been called (a worker calls it after its renderer is
// initialised), so they hit requests, not start-up.
#pragma once

#include <optional>

#include "api/error.hpp"

namespace swatchd::compute {

enum class Fault { Device, Alloc, Shader, Slow };
inline constexpr int kSlowRenderMs = 3000;

// The error to return instead of doing the operation, when SWATCHD_FAULT names `fault` (and,
// for alloc and shader, faults are armed); nullopt otherwise.
std::optional<api::ApiError> injected_fault(Fault fault);
// True when SWATCHD_FAULT names `fault` and it may fire now.
bool fault_active(Fault fault);
void arm_render_faults();

}  // namespace swatchd::compute
