// The Vulkan device of the probe-kernel tests (optics_test, texture_sampling_test): created once
// per test binary, without the renderer (the probes run their own small kernels).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

inline Device& probe_device() {
  static std::unique_ptr<Device> d = [] {
    auto r = Device::create("");
    if (!r) {
      ADD_FAILURE() << "no Vulkan device: " << r.error().detail;
      std::abort();
    }
    return std::move(*r);
  }();
  return *d;
}

}  // namespace swatchd::compute
