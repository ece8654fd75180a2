#include "api/sampler.hpp"

#include <algorithm>

namespace swatchd::api {
namespace {

using S = SamplerSpec;

constexpr SamplerEnum kMagFilters[] = {{S::kNearest, "NEAREST"}, {S::kLinear, "LINEAR"}};
constexpr SamplerEnum kMinFilters[] = {{S::kNearest, "NEAREST"},
                                       {S::kLinear, "LINEAR"},
                                       {S::kNearestMipmapNearest, "NEAREST_MIPMAP_NEAREST"},
                                       {S::kLinearMipmapNearest, "LINEAR_MIPMAP_NEAREST"},
                                       {S::kNearestMipmapLinear, "NEAREST_MIPMAP_LINEAR"},
                                       {S::kLinearMipmapLinear, "LINEAR_MIPMAP_LINEAR"}};
constexpr SamplerEnum kWraps[] = {{S::kClampToEdge, "CLAMP_TO_EDGE"},
                                  {S::kMirroredRepeat, "MIRRORED_REPEAT"},
                                  {S::kRepeat, "REPEAT"}};

bool is_one_of(std::span<const SamplerEnum> allowed, int value) {
  return std::any_of(allowed.begin(), allowed.end(),
                     [value](const SamplerEnum& e) { return e.value == value; });
}

}  // namespace

std::span<const SamplerEnum> mag_filter_values() {
  return kMagFilters;
}
std::span<const SamplerEnum> min_filter_values() {
  return kMinFilters;
}
std::span<const SamplerEnum> wrap_values() {
  return kWraps;
}

bool is_mag_filter(int value) {
  return is_one_of(kMagFilters, value);
}
bool is_min_filter(int value) {
  return is_one_of(kMinFilters, value);
}
bool is_wrap(int value) {
  return is_one_of(kWraps, value);
}

SamplerSpec valid_or_default(const SamplerSpec& sampler) {
  const SamplerSpec d;
  SamplerSpec out;
  out.mag_filter = is_mag_filter(sampler.mag_filter) ? sampler.mag_filter : d.mag_filter;
  out.min_filter = is_min_filter(sampler.min_filter) ? sampler.min_filter : d.min_filter;
  out.wrap_s = is_wrap(sampler.wrap_s) ? sampler.wrap_s : d.wrap_s;
  out.wrap_t = is_wrap(sampler.wrap_t) ? sampler.wrap_t : d.wrap_t;
  return out;
}

}  // namespace swatchd::api
