// env_table.comp's tables: per prefiltered environment, swatch size and turn of the map, what
// a plain split-sum swatch's pixels see of the environment (swatch.comp's ENV_TABLE). Built by
// one dispatch on first use, kept least recently used first within a byte budget.
#pragma once

#include <array>
#include <cstddef>
#include <list>
#include <memory>
#include <mutex>

#include "api/error.hpp"
#include "compute/environment.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

class EnvironmentTables {
 public:
  static constexpr std::size_t kMaxBytes = std::size_t(64) << 20;
  explicit EnvironmentTables(Device& device) : device_(device) {}

  // The bytes of the table for `size` with `levels` prefiltered levels.
  static std::size_t table_bytes(int size, int levels);
  // The table of `env` at this size and turn (environment_frame), built if missing; nullptr
  // when it would take more than half of kMaxBytes (the kernel then reads the map): 512 x 512
  // with 6 levels takes 29 MB.
  // Thread-safe.
  api::Expected<std::shared_ptr<const Buffer>> get(
      const std::shared_ptr<const PrefilteredEnvironment>& env, int size,
      const std::array<float, 4>& frame);

 private:
  struct Entry {
    std::weak_ptr<const PrefilteredEnvironment> env;  // owner compared: never a reused address
    int size;
    std::array<float, 4> frame;
    std::shared_ptr<const Buffer> table;
  };
  api::Expected<std::shared_ptr<const Buffer>> build(const PrefilteredEnvironment& env, int size,
                                                     const std::array<float, 4>& frame);

  Device& device_;
  std::mutex mutex_;
  std::list<Entry> entries_;  // most recently used first
  std::size_t bytes_ = 0;
};

}  // namespace swatchd::compute
