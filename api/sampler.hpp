// A glTF sampler and the one validator of its fields: glTF 2.0's enum values (WebGL constants)
// for magFilter, minFilter, wrapS and wrapT. The upload reader rejects anything else; server/
// uses valid_or_default before handing a sampler to the renderer.
#pragma once

#include <span>

namespace swatchd::api {

// glTF leaves the filters "undefined" when absent; ours are LINEAR / LINEAR_MIPMAP_LINEAR then.
struct SamplerSpec {
  static constexpr int kNearest = 9728, kLinear = 9729;
  static constexpr int kNearestMipmapNearest = 9984, kLinearMipmapNearest = 9985,
                       kNearestMipmapLinear = 9986, kLinearMipmapLinear = 9987;
  static constexpr int kClampToEdge = 33071, kMirroredRepeat = 33648, kRepeat = 10497;

  int mag_filter = kLinear;              // NEAREST or LINEAR
  int min_filter = kLinearMipmapLinear;  // NEAREST, LINEAR or one of the four *_MIPMAP_*
  int wrap_s = kRepeat;                  // CLAMP_TO_EDGE, MIRRORED_REPEAT or REPEAT
  int wrap_t = kRepeat;
};

// One allowed value of a sampler field, with glTF's name for it ("NEAREST").
struct SamplerEnum {
  int value;
  const char* name;
};
std::span<const SamplerEnum> mag_filter_values();
std::span<const SamplerEnum> min_filter_values();
std::span<const SamplerEnum> wrap_values();

bool is_mag_filter(int value);
bool is_min_filter(int value);
bool is_wrap(int value);

// The sampler with each field that is not one of glTF's values replaced by SamplerSpec{}'s.
SamplerSpec valid_or_default(const SamplerSpec& sampler);

}  // namespace swatchd::api
