#include "compute/environment_cache.hpp"

#include "compute/environment_store.hpp"

namespace swatchd::compute {

PrefilterSettings prefilter_settings(const api::Quality& q) {
  PrefilterSettings p;
  p.max_base_width = q.env_width;
  p.samples = q.prefilter_samples;
  p.specular_levels = q.specular_levels;
  p.irradiance_width = q.irradiance_width;
  return p;
}

api::Expected<std::shared_ptr<const PrefilteredEnvironment>> EnvironmentCache::get(
    const RenderSettings& s, const PrefilterSettings& settings, bool* hit) {
  const std::string key = environment_key(s) + "|" + settings.key();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = prefiltered_.begin(); it != prefiltered_.end(); ++it)
    if (it->first == key) {
      prefiltered_.splice(prefiltered_.begin(), prefiltered_, it);
      if (hit != nullptr) *hit = true;
      return prefiltered_.front().second;
    }
  if (hit != nullptr) *hit = false;
  // A built-in map is the program's own, so its prefiltered form can be kept on disk for the
  // next start (compute/environment_store.hpp); uploaded and --env-dir maps are not kept.
  const bool builtin_map = !s.custom_environment && !s.environment_file;
  std::optional<PrefilteredEnvironment> stored;
  if (builtin_map) stored = load_stored_environment(device_, environment_key(s), settings);
  if (!stored) {
    auto image = source(s);
    if (!image) return image.error();
    auto pre = prefilter_environment(device_, **image, settings);
    if (!pre) return pre.error();
    if (builtin_map) store_environment(device_, environment_key(s), settings, *pre);
    stored = std::move(*pre);
  }
  prefiltered_.emplace_front(key,
                             std::make_shared<const PrefilteredEnvironment>(std::move(*stored)));
  if (prefiltered_.size() > max_prefiltered_) prefiltered_.pop_back();
  return prefiltered_.front().second;
}

// The decoded map behind a miss. An --env-dir map is not kept decoded: it is read again only for
// prefilter settings not yet cached.
api::Expected<std::shared_ptr<const EnvironmentImage>> EnvironmentCache::source(
    const RenderSettings& s) {
  if (s.custom_environment) return s.custom_environment;
  if (s.environment_file) {
    if (!load_file_)
      return api::make_error(api::ErrorCode::Internal,
                             "this renderer was created without an environment file loader");
    return load_file_(*s.environment_file);
  }
  if (auto image = builtin(s.environment)) return image;
  return api::make_error(api::ErrorCode::InvalidOption,
                         "environment: '" + s.environment + "' is not a built-in environment",
                         "environment");
}

// Built-in maps are baked once (on the CPU) and kept: other prefilter settings reuse them.
std::shared_ptr<const EnvironmentImage> EnvironmentCache::builtin(const std::string& name) {
  if (auto it = builtins_.find(name); it != builtins_.end()) return it->second;
  auto image = make_builtin_environment(name);
  if (image) builtins_[name] = image;  // unknown names are not remembered
  return image;
}

}  // namespace swatchd::compute
