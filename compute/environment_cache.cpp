#include "compute/environment_cache.hpp"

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
    const std::string& name, const std::shared_ptr<const EnvironmentImage>& custom,
    const PrefilterSettings& settings) {
  const std::string key = (custom ? custom->key : "builtin:" + name) + "|" + settings.key();
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = prefiltered_.begin(); it != prefiltered_.end(); ++it)
    if (it->first == key) {
      prefiltered_.splice(prefiltered_.begin(), prefiltered_, it);
      return prefiltered_.front().second;
    }
  const std::shared_ptr<const EnvironmentImage> image = custom ? custom : builtin(name);
  if (!image)
    return api::make_error(api::ErrorCode::InvalidOption,
                           "environment: '" + name + "' is not a built-in environment",
                           "environment");
  auto pre = prefilter_environment(device_, *image, settings);
  if (!pre) return pre.error();
  prefiltered_.emplace_front(key, std::make_shared<const PrefilteredEnvironment>(std::move(*pre)));
  if (prefiltered_.size() > max_prefiltered_) prefiltered_.pop_back();
  return prefiltered_.front().second;
}

// Built-in maps are baked once (on the CPU) and kept: other prefilter settings reuse them.
std::shared_ptr<const EnvironmentImage> EnvironmentCache::builtin(const std::string& name) {
  if (auto it = builtins_.find(name); it != builtins_.end()) return it->second;
  auto image = make_builtin_environment(name);
  if (image) builtins_[name] = image;  // unknown names are not remembered
  return image;
}

}  // namespace swatchd::compute
