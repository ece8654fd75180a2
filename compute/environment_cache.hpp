// The one environment cache: prefiltered environments by source key (environment_key) and
// prefilter settings, least recently used out, and the built-in maps, baked once. A source is
// read only on a miss: an uploaded map arrives decoded in RenderSettings::custom_environment, an
// --env-dir map is read through the renderer's EnvironmentFileLoader, so a cached map costs a
// request nothing but a stat() in server/ (server/environment_files). A built-in map's
// prefiltered form is also kept in the cache folder (compute/environment_store.hpp).
#pragma once

#include <cstddef>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "api/error.hpp"
#include "api/quality.hpp"
#include "compute/environment.hpp"
#include "compute/renderer.hpp"

namespace swatchd::compute {

PrefilterSettings prefilter_settings(const api::Quality& quality);

class EnvironmentCache {
 public:
  EnvironmentCache(Device& device, EnvironmentFileLoader load_file, std::size_t max_prefiltered = 8)
      : device_(device), load_file_(std::move(load_file)), max_prefiltered_(max_prefiltered) {}

  // The lighting of `s` (see RenderSettings::environment), prefiltered with `p`. Thread-safe; a
  // miss reads and prefilters under the cache's lock. `hit`, if given, says which it was.
  api::Expected<std::shared_ptr<const PrefilteredEnvironment>> get(const RenderSettings& s,
                                                                   const PrefilterSettings& p,
                                                                   bool* hit = nullptr);

 private:
  api::Expected<std::shared_ptr<const EnvironmentImage>> source(const RenderSettings& s);
  std::shared_ptr<const EnvironmentImage> builtin(const std::string& name);

  Device& device_;
  const EnvironmentFileLoader load_file_;
  const std::size_t max_prefiltered_;
  std::mutex mutex_;
  // Most recently used first.
  std::list<std::pair<std::string, std::shared_ptr<const PrefilteredEnvironment>>> prefiltered_;
  std::map<std::string, std::shared_ptr<const EnvironmentImage>> builtins_;
};

}  // namespace swatchd::compute
