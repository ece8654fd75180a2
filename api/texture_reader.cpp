#include "api/texture_reader.hpp"

#include <cstdint>
#include <span>
#include <string>

#include "api/extension_names.hpp"
#include "api/sampler.hpp"

namespace swatchd::api::upload {
namespace {

// "9728 (NEAREST), 9729 (LINEAR)"
std::string list_of(std::span<const SamplerEnum> allowed) {
  std::string list;
  for (const auto& a : allowed) {
    list += (list.empty() ? "" : ", ") + std::to_string(a.value) + " (" + a.name + ")";
  }
  return list;
}

Err read_enum(const json& obj, const char* key, const std::string& base,
              std::span<const SamplerEnum> allowed, int& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  std::uint64_t u = 0;
  if (!as_uint(*v, pointer, key, INT32_MAX, u)) {
    for (const auto& a : allowed) {
      if (static_cast<std::uint64_t>(a.value) == u) {
        out = a.value;
        return std::nullopt;
      }
    }
  }
  return invalid(pointer,
                 std::string(key) + " = " + show(*v) + " is not one of " + list_of(allowed));
}

Err read_sampler(const json& s, std::size_t index, SamplerSpec& out) {
  const std::string p = at("/samplers", index);
  out = SamplerSpec{};
  SWATCHD_TRY(read_enum(s, "magFilter", p, mag_filter_values(), out.mag_filter));
  SWATCHD_TRY(read_enum(s, "minFilter", p, min_filter_values(), out.min_filter));
  SWATCHD_TRY(read_enum(s, "wrapS", p, wrap_values(), out.wrap_s));
  return read_enum(s, "wrapT", p, wrap_values(), out.wrap_t);
}

// EXT_texture_webp: {"source": image index}, an object; its source replaces the core one, which
// stays as the fallback when the extension is not required.
Err read_webp_source(const json& t, const std::string& p, std::size_t image_count,
                     bool webp_required, TextureSource& ts) {
  const json* ext = member(t, "extensions");
  if (ext == nullptr) return std::nullopt;
  const std::string ep = at(p, "extensions");
  if (!ext->is_object()) return invalid(ep, "extensions = " + show(*ext) + " is not an object");
  const json* webp = member(*ext, std::string(kTextureWebp).c_str());
  if (webp == nullptr) return std::nullopt;
  const std::string wp = at(ep, kTextureWebp);
  if (!webp->is_object())
    return invalid(wp, std::string(kTextureWebp) + " = " + show(*webp) + " is not an object");
  const json* src = member(*webp, "source");
  if (src == nullptr) return invalid(at(wp, "source"), "EXT_texture_webp.source is required");
  int image = -1;
  SWATCHD_TRY(as_index(*src, at(wp, "source"), "source", image_count, "image", image));
  ts.fallback_image = webp_required ? -1 : ts.image;
  ts.image = image;
  return std::nullopt;
}

}  // namespace

Err read_samplers(const json* samplers, std::vector<SamplerSpec>& out) {
  out.resize(count_of(samplers));
  for (std::size_t i = 0; i < out.size(); ++i) {
    SWATCHD_TRY(read_sampler((*samplers)[i], i, out[i]));
  }
  return std::nullopt;
}

Err read_textures(const json* textures, std::size_t image_count, std::size_t sampler_count,
                  bool webp_required, std::vector<TextureSource>& out) {
  for (std::size_t i = 0; i < count_of(textures); ++i) {
    const json& t = (*textures)[i];
    const std::string p = at("/textures", i);
    TextureSource ts;
    if (const json* src = member(t, "source")) {
      SWATCHD_TRY(as_index(*src, at(p, "source"), "source", image_count, "image", ts.image));
    }
    if (const json* s = member(t, "sampler")) {
      SWATCHD_TRY(as_index(*s, at(p, "sampler"), "sampler", sampler_count, "sampler", ts.sampler));
    }
    SWATCHD_TRY(read_webp_source(t, p, image_count, webp_required, ts));
    out.push_back(ts);
  }
  return std::nullopt;
}

}  // namespace swatchd::api::upload
