// The renderer's environment cache: prefiltered environments by source key and prefilter
// settings (least recently used out), and the built-in maps, baked once. A user map arrives
// decoded in RenderSettings::custom_environment (server/ decodes it, and keeps decoded map
// files: the decoded image must cross to a worker process, docs/architecture.md), so only its
// prefiltered form, device memory that only compute/ can hold, is kept here.
#pragma once

#include <cstddef>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "api/error.hpp"
#include "api/quality.hpp"
#include "compute/environment.hpp"

namespace swatchd::compute {

PrefilterSettings prefilter_settings(const api::Quality& quality);

class EnvironmentCache {
 public:
  explicit EnvironmentCache(Device& device, std::size_t max_prefiltered = 8)
      : device_(device), max_prefiltered_(max_prefiltered) {}

  // The prefiltered form of `custom` when it is set, else of the built-in map `name`.
  // Thread-safe; a miss prefilters under the cache's lock.
  api::Expected<std::shared_ptr<const PrefilteredEnvironment>> get(
      const std::string& name, const std::shared_ptr<const EnvironmentImage>& custom,
      const PrefilterSettings& settings);

 private:
  std::shared_ptr<const EnvironmentImage> builtin(const std::string& name);

  Device& device_;
  const std::size_t max_prefiltered_;
  std::mutex mutex_;
  // Most recently used first.
  std::list<std::pair<std::string, std::shared_ptr<const PrefilteredEnvironment>>> prefiltered_;
  std::map<std::string, std::shared_ptr<const EnvironmentImage>> builtins_;
};

}  // namespace swatchd::compute
