#include "server/texture_decode.hpp"

#include "api/box_filter.hpp"
#include "api/srgb8.hpp"
#include "server/oiio_codecs.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

namespace swatchd::server {
namespace {

using Clock = std::chrono::steady_clock;

struct SamplerCodes {
  int mag = api::SamplerSpec::kLinear, min = api::SamplerSpec::kLinearMipmapLinear;
  int wrap_s = api::SamplerSpec::kRepeat, wrap_t = api::SamplerSpec::kRepeat;
  auto tie() const { return std::tie(mag, min, wrap_s, wrap_t); }
};

// glTF: "When undefined, a sampler with repeat wrapping and auto filtering SHOULD be used";
// auto = LINEAR magnification, LINEAR_MIPMAP_LINEAR minification (trilinear), which is what
// api::SamplerSpec{} holds, and what api::valid_or_default puts in place of an invalid field.
SamplerCodes sampler_codes(const api::Asset& asset, int index) {
  api::SamplerSpec sp;
  if (index >= 0 && std::size_t(index) < asset.samplers.size())
    sp = asset.samplers[std::size_t(index)];
  sp = api::valid_or_default(sp);
  return {sp.mag_filter, sp.min_filter, sp.wrap_s, sp.wrap_t};
}

// One stored texture: an image with a sampler in a colour space.
struct UseKey {
  int image = -1;
  SamplerCodes sampler;
  bool srgb = false;
  bool operator<(const UseKey& o) const {
    return std::tuple(image, sampler.tie(), srgb) < std::tuple(o.image, o.sampler.tie(), o.srgb);
  }
};

struct SlotUse {
  std::size_t job = 0;
  int slot = 0;
  int gltf_texture = -1;
  UseKey key;
};

struct ImageFailure {
  std::string code, reason;
};

std::uint32_t le(const std::string& s, std::size_t at, int bytes) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data() + at);
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// The canvas size a WebP file declares, from its first chunk (RFC 9649): VP8X (extended: 24-bit
// width - 1 and height - 1), VP8L (lossless: 14-bit fields after the 0x2f signature) or "VP8 "
// (lossy: 14-bit fields after the 9d 01 2a start code). False with `why` when it has none.
bool webp_declared_size(const std::string& b, long long& w, long long& h, std::string& why) {
  if (b.size() < 30) return why = "WebP shorter than its first chunk header", false;
  const std::string chunk = b.substr(12, 4);
  if (chunk == "VP8X") {
    w = le(b, 24, 3) + 1ll, h = le(b, 27, 3) + 1ll;
  } else if (chunk == "VP8L") {
    if (static_cast<unsigned char>(b[20]) != 0x2f)
      return why = "WebP lossless chunk without its signature", false;
    const std::uint32_t bits = le(b, 21, 4);
    w = (bits & 0x3fffu) + 1ll, h = ((bits >> 14) & 0x3fffu) + 1ll;
  } else if (chunk == "VP8 ") {
    if (b.compare(23, 3, "\x9d\x01\x2a") != 0)
      return why = "WebP lossy chunk without its start code", false;
    w = le(b, 26, 2) & 0x3fffu, h = le(b, 28, 2) & 0x3fffu;
    if (w == 0 || h == 0) return why = "WebP declares a zero size", false;
  } else {
    return why = "WebP whose first chunk is not VP8, VP8L or VP8X", false;
  }
  return true;
}

std::uint32_t be32(const std::string& s, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data() + at);
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         std::uint32_t(p[3]);
}

std::size_t mip_texels(int w, int h) {
  std::size_t n = 0;
  for (int k = 0; k < 15; ++k) {
    const int lw = std::max(1, w >> k), lh = std::max(1, h >> k);
    n += std::size_t(lw) * std::size_t(lh);
    if (lw == 1 && lh == 1) break;
  }
  return n;
}

std::string material_label(const api::Material& m) {
  return "material " + std::to_string(m.index) + (m.name.empty() ? "" : " \"" + m.name + "\"");
}

}  // namespace

void fit_within(int w, int h, int side, int& nw, int& nh) {
  nw = w, nh = h;
  side = std::max(side, 1);
  if (w <= side && h <= side) return;
  const double f = double(side) / double(std::max(w, h));
  nw = std::clamp(int(std::lround(w * f)), 1, side);
  nh = std::clamp(int(std::lround(h * f)), 1, side);
}

std::vector<std::uint8_t> downscale_rgba8(const std::vector<std::uint8_t>& rgba, int w, int h,
                                          int nw, int nh, bool srgb) {
  // Streams over destination rows: each source row is converted to float (linear light for
  // colour), filtered horizontally, and accumulated into the destination row it overlaps.
  std::array<float, 256> to_lin = api::srgb8_to_linear_table(), to_unit{};
  for (int i = 0; i < 256; ++i) to_unit[std::size_t(i)] = float(i) / 255.0f;
  if (!srgb) to_lin = to_unit;
  const auto tx = api::box_taps(w, nw), ty = api::box_taps(h, nh);
  const bool integer_x = w % nw == 0;  // every tap weight 1 / r
  const int rx = w / nw;
  std::vector<float> src_row(std::size_t(w) * 4), h_row(std::size_t(nw) * 4),
      acc(std::size_t(nw) * 4);
  std::vector<std::uint8_t> out(std::size_t(nw) * nh * 4);
  for (int y = 0; y < nh; ++y) {
    std::fill(acc.begin(), acc.end(), 0.0f);
    const api::BoxTaps& ty_taps = ty[std::size_t(y)];
    for (std::size_t k = 0; k < ty_taps.w.size(); ++k) {
      const std::uint8_t* p = &rgba[(std::size_t(ty_taps.first) + k) * w * 4];
      for (int x = 0; x < w; ++x) {
        src_row[std::size_t(x) * 4 + 0] = to_lin[p[x * 4 + 0]];
        src_row[std::size_t(x) * 4 + 1] = to_lin[p[x * 4 + 1]];
        src_row[std::size_t(x) * 4 + 2] = to_lin[p[x * 4 + 2]];
        src_row[std::size_t(x) * 4 + 3] = to_unit[p[x * 4 + 3]];
      }
      if (integer_x) {
        const float inv = 1.0f / float(rx);
        for (int x = 0; x < nw; ++x) {
          float c4[4] = {0, 0, 0, 0};
          const float* q = &src_row[std::size_t(x) * rx * 4];
          for (int j = 0; j < rx; ++j)
            for (int c = 0; c < 4; ++c) c4[c] += q[j * 4 + c];
          for (int c = 0; c < 4; ++c) h_row[std::size_t(x) * 4 + c] = c4[c] * inv;
        }
      } else {
        for (int x = 0; x < nw; ++x) {
          const api::BoxTaps& t = tx[std::size_t(x)];
          float c4[4] = {0, 0, 0, 0};
          for (std::size_t j = 0; j < t.w.size(); ++j)
            for (int c = 0; c < 4; ++c)
              c4[c] += t.w[j] * src_row[(std::size_t(t.first) + j) * 4 + c];
          for (int c = 0; c < 4; ++c) h_row[std::size_t(x) * 4 + c] = c4[c];
        }
      }
      const float wy = ty_taps.w[k];
      for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += wy * h_row[i];
    }
    std::uint8_t* d = &out[std::size_t(y) * nw * 4];
    for (int x = 0; x < nw; ++x) {
      const float* c4 = &acc[std::size_t(x) * 4];
      for (int c = 0; c < 3; ++c)
        d[x * 4 + c] = srgb ? api::linear_to_srgb8(c4[c]) : api::linear_to_unorm8(c4[c]);
      d[x * 4 + 3] = api::linear_to_unorm8(c4[3]);
    }
  }
  return out;
}

DecodedTexture decode_texture_rgba8(const std::string& bytes, std::size_t max_pixels,
                                    int max_side) {
  DecodedTexture out;
  const auto fail = [&](const char* code, std::string why) {
    out.ok = false;
    out.code = code;
    out.reason = std::move(why);
    out.rgba.clear();
    return out;
  };
  const auto size_text = [](long long w, long long h) {
    return std::to_string(w) + "x" + std::to_string(h);
  };
  const auto over = [&](long long w, long long h) {
    return w > max_side || h > max_side ||
           static_cast<unsigned long long>(w) * static_cast<unsigned long long>(h) > max_pixels;
  };
  const std::string limit_text = "the limit is " + std::to_string(max_pixels) + " pixels and " +
                                 std::to_string(max_side) + " per side";
  const bool png = bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool jpeg = bytes.size() >= 3 && std::memcmp(bytes.data(), "\xFF\xD8\xFF", 3) == 0;
  const bool webp = bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 &&
                    std::memcmp(bytes.data() + 8, "WEBP", 4) == 0;
  if (!png && !jpeg && !webp)
    return fail("texture_undecodable", "not PNG, JPEG or WebP (by magic bytes)");
  if (webp) {  // the declared size, before the decoder sees a byte
    long long w = 0, h = 0;
    std::string why;
    if (!webp_declared_size(bytes, w, h, why)) return fail("texture_undecodable", why);
    out.declared_width = int(w), out.declared_height = int(h);
    if (over(w, h))
      return fail("texture_too_large", "WebP declares " + size_text(w, h) + "; " + limit_text);
  }
  if (png) {  // the declared size, before the decoder sees a byte
    if (bytes.size() < 24 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
      return fail("texture_undecodable", "PNG without an IHDR chunk");
    const long long w = be32(bytes, 16), h = be32(bytes, 20);
    if (w == 0 || h == 0) return fail("texture_undecodable", "PNG declares a zero size");
    out.declared_width = int(std::min<long long>(w, 1ll << 30));
    out.declared_height = int(std::min<long long>(h, 1ll << 30));
    if (over(w, h))
      return fail("texture_too_large", "PNG declares " + size_text(w, h) + "; " + limit_text);
  }
  const char* name = png ? "texture.png" : jpeg ? "texture.jpg" : "texture.webp";
  const char* format = png ? "PNG" : jpeg ? "JPEG" : "WebP";
  auto codecs = oiio_codecs();
  if (!codecs) return fail("texture_undecodable", codecs.error().detail);
  DecodedTexture decoded = (*codecs)->decode_texture(bytes, name, format, max_pixels, max_side);
  if (decoded.declared_width == 0) {  // the decoder failed before reading a header
    decoded.declared_width = out.declared_width;
    decoded.declared_height = out.declared_height;
  }
  return decoded;
}

api::Expected<TextureResolution> resolve_textures(const api::Asset& asset,
                                                  std::vector<compute::SwatchJob>& jobs,
                                                  const api::Limits& limits,
                                                  const TextureDecodeOptions& options) {
  const auto t0 = Clock::now();
  TextureResolution res;
  res.job_warnings.resize(jobs.size());
  res.side_limit = std::max(options.max_side, 1);

  const auto warn = [&](std::size_t job, int slot, const std::string& code,
                        const std::string& what) {
    const api::Material& m = jobs[job].material;
    api::Warning w{
        code,
        material_label(m) + ": " + api::texture_slot_name(api::TextureSlot(slot)) + " " + what,
        api::slot_pointer(m.index, api::TextureSlot(slot))};
    res.job_warnings[job].push_back(w);
    jobs[job].material.warnings.push_back(std::move(w));
  };
  const auto clear_slot = [&](std::size_t job, int slot, const std::string& code,
                              const std::string& what) {
    jobs[job].material.textures[std::size_t(slot)].texture = -1;
    warn(job, slot, code, what + "; the slot is rendered without its texture");
  };

  // 1. What the jobs sample; references that cannot resolve are cleared now.
  std::vector<SlotUse> uses;
  std::vector<int> image_order;  // first-use order, each image once
  for (std::size_t j = 0; j < jobs.size(); ++j)
    for (int s = 0; s < api::kTextureSlotCount; ++s) {
      const api::TextureRef& ref = jobs[j].material.textures[std::size_t(s)];
      if (!ref.present()) continue;
      const std::string tex_ptr = "/textures/" + std::to_string(ref.texture);
      if (std::size_t(ref.texture) >= asset.textures.size()) {
        clear_slot(j, s, "texture_missing",
                   "uses texture " + std::to_string(ref.texture) + ", which does not exist");
        continue;
      }
      const api::TextureSource& src = asset.textures[std::size_t(ref.texture)];
      if (src.image < 0 || std::size_t(src.image) >= asset.images.size()) {
        clear_slot(j, s, "texture_missing",
                   "uses texture " + std::to_string(ref.texture) + " (" + tex_ptr +
                       "), which has no PNG, JPEG or WebP source image");
        continue;
      }
      const api::ImageSource& img = asset.images[std::size_t(src.image)];
      if (!img.available) {
        clear_slot(j, s, "texture_missing",
                   "uses image " + img.pointer +
                       ", which is unavailable (not in the upload, or not PNG, JPEG or WebP)");
        continue;
      }
      UseKey key{src.image, sampler_codes(asset, src.sampler),
                 api::texture_slot_is_srgb(api::TextureSlot(s))};
      uses.push_back({j, s, ref.texture, key});
      if (std::find(image_order.begin(), image_order.end(), src.image) == image_order.end())
        image_order.push_back(src.image);
    }

  // 2. Decode each image once, then one TextureImage per (image, sampler, colour space).
  std::map<UseKey, int> stored;        // -> index into res.textures
  std::map<int, ImageFailure> failed;  // image -> why
  const auto decode_image = [&](int image) {
    const api::ImageSource& img = asset.images[std::size_t(image)];
    const std::size_t remaining = limits.max_total_pixels > res.decoded_pixels
                                      ? limits.max_total_pixels - res.decoded_pixels
                                      : 0;
    DecodedTexture d = decode_texture_rgba8(img.bytes, std::min(limits.max_image_pixels, remaining),
                                            options.max_declared_side);
    if (!d.ok) {
      const unsigned long long declared =
          static_cast<unsigned long long>(d.declared_width) * d.declared_height;
      if (d.code == "texture_too_large" && declared <= limits.max_image_pixels &&
          d.declared_width <= options.max_declared_side &&
          d.declared_height <= options.max_declared_side) {  // within the per-image limit
        d.code = "texture_budget_exceeded";
        d.reason = "decoding its " + std::to_string(d.declared_width) + "x" +
                   std::to_string(d.declared_height) + " pixels would take the request over " +
                   std::to_string(limits.max_total_pixels) + " decoded pixels";
      }
      failed[image] = {d.code, d.reason};
      return;
    }
    ++res.images_decoded;
    res.decoded_pixels += std::size_t(d.width) * std::size_t(d.height);
    res.decoded_bytes += d.rgba.size();
    for (const SlotUse& u : uses) {
      if (u.key.image != image || stored.count(u.key)) continue;
      compute::TextureImage t;
      fit_within(d.width, d.height, res.side_limit, t.width, t.height);
      t.rgba = (t.width == d.width && t.height == d.height)
                   ? d.rgba
                   : downscale_rgba8(d.rgba, d.width, d.height, t.width, t.height, u.key.srgb);
      t.mag_filter = u.key.sampler.mag, t.min_filter = u.key.sampler.min;
      t.wrap_s = u.key.sampler.wrap_s, t.wrap_t = u.key.sampler.wrap_t;
      t.srgb = u.key.srgb;
      stored[u.key] = int(res.textures.size());
      res.textures.push_back(std::move(t));
    }
  };
  for (const int image : image_order) decode_image(image);
  // EXT_texture_webp: a texture whose WebP image failed samples its fallback (the core source,
  // when the extension is not required), decoded now; the WebP failure is then not reported.
  std::vector<int> fallbacks;
  for (SlotUse& u : uses) {
    if (!failed.count(u.key.image)) continue;
    const int fallback = asset.textures[std::size_t(u.gltf_texture)].fallback_image;
    if (fallback < 0 || std::size_t(fallback) >= asset.images.size() ||
        !asset.images[std::size_t(fallback)].available)
      continue;
    u.key.image = fallback;
    if (std::find(fallbacks.begin(), fallbacks.end(), fallback) == fallbacks.end())
      fallbacks.push_back(fallback);
  }
  for (const int image : fallbacks) {  // decoded again only for a use not stored yet
    const bool needed = std::any_of(uses.begin(), uses.end(), [&](const SlotUse& u) {
      return u.key.image == image && !stored.count(u.key);
    });
    if (needed && !failed.count(image)) decode_image(image);
  }

  // 3. The texel budget of the batch (with mip chains): halve the side limit until it fits.
  const auto texel_bytes = [&](int side) {
    std::size_t total = 0;
    for (const auto& t : res.textures) {
      int w, h;
      fit_within(t.width, t.height, side, w, h);
      total += mip_texels(w, h) * 4;
    }
    return total;
  };
  std::vector<bool> reduced(res.textures.size(), false);
  if (texel_bytes(res.side_limit) > options.max_texel_bytes) {
    while (res.side_limit > 16 && texel_bytes(res.side_limit) > options.max_texel_bytes)
      res.side_limit /= 2;
    for (std::size_t i = 0; i < res.textures.size(); ++i) {
      auto& t = res.textures[i];
      int w, h;
      fit_within(t.width, t.height, res.side_limit, w, h);
      if (w == t.width && h == t.height) continue;
      t.rgba = downscale_rgba8(t.rgba, t.width, t.height, w, h, t.srgb);
      t.width = w, t.height = h;
      reduced[i] = true;
    }
  }

  // 4. Rewrite the slots to batch indices.
  for (const SlotUse& u : uses) {
    const api::ImageSource& img = asset.images[std::size_t(u.key.image)];
    if (auto f = failed.find(u.key.image); f != failed.end()) {
      clear_slot(u.job, u.slot, f->second.code,
                 "uses image " + img.pointer + ": " + f->second.reason);
      continue;
    }
    const int index = stored.at(u.key);
    jobs[u.job].material.textures[std::size_t(u.slot)].texture = index;
    if (reduced[std::size_t(index)])
      warn(u.job, u.slot, "texture_downscaled",
           "uses image " + img.pointer + ", stored at " +
               std::to_string(res.textures[std::size_t(index)].width) + "x" +
               std::to_string(res.textures[std::size_t(index)].height) +
               " to keep the batch's textures within " + std::to_string(options.max_texel_bytes) +
               " bytes");
  }
  for (const auto& t : res.textures) res.texture_bytes += t.rgba.size();
  res.decode_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return res;
}

}  // namespace swatchd::server
