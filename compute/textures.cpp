#include "compute/textures.hpp"

#include <algorithm>
#include <cmath>

namespace swatchd::compute {
namespace {

const std::array<float, 256>& srgb_table() {
  static const std::array<float, 256> t = [] {
    std::array<float, 256> out{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      out[std::size_t(i)] =
          float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return out;
  }();
  return t;
}

// thresholds[k] = linear value of the sRGB code k + 0.5: codes below it round to k or less.
const std::array<float, 255>& srgb_thresholds() {
  static const std::array<float, 255> t = [] {
    std::array<float, 255> out{};
    for (int k = 0; k < 255; ++k) {
      const double c = (k + 0.5) / 255.0;
      out[std::size_t(k)] =
          float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return out;
  }();
  return t;
}

std::uint8_t linear_to_unorm8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return std::uint8_t(std::lround(v * 255.0f));
}

int sanitize_filter(int f, bool mag) {
  if (f == kFilterNearest || f == kFilterLinear) return f;
  if (!mag && f >= kFilterNearestMipmapNearest && f <= kFilterLinearMipmapLinear) return f;
  return mag ? kFilterLinear : kFilterLinearMipmapLinear;
}

int sanitize_wrap(int w) {
  return w == kWrapClampToEdge || w == kWrapMirroredRepeat || w == kWrapRepeat ? w : kWrapRepeat;
}

float finite_or(float v, float fallback) { return std::isfinite(v) ? v : fallback; }

// Per destination index: the source range and the weights (area of overlap / footprint).
struct Taps {
  int first = 0;
  std::vector<float> w;
};

std::vector<Taps> box_taps(int n, int m) {
  std::vector<Taps> out(std::size_t(std::max(m, 0)));
  const double ratio = double(n) / double(m);
  for (int i = 0; i < m; ++i) {
    const double a = i * ratio, b = (i + 1) * ratio;
    const int j0 = int(std::floor(a));
    const int j1 = std::min(n, int(std::ceil(b)));
    Taps& t = out[std::size_t(i)];
    t.first = j0;
    for (int j = j0; j < j1; ++j) {
      const double overlap = std::min(b, double(j + 1)) - std::max(a, double(j));
      t.w.push_back(float(std::max(overlap, 0.0) / ratio));
    }
  }
  return out;
}

}  // namespace

int texture_level_count(int width, int height) {
  if (width < 1 || height < 1) return 0;
  int side = std::max(width, height), levels = 1;
  while (side > 1 && levels < kTextureMaxLevels) side >>= 1, ++levels;
  return levels;
}

std::size_t texture_texel_count(int width, int height, int levels) {
  std::size_t n = 0;
  for (int k = 0; k < levels; ++k)
    n += std::size_t(std::max(1, width >> k)) * std::size_t(std::max(1, height >> k));
  return n;
}

bool texture_image_valid(const TextureImage& image) {
  return image.width >= 1 && image.height >= 1 &&
         image.rgba.size() == std::size_t(image.width) * std::size_t(image.height) * 4;
}

float srgb8_to_linear(std::uint8_t code) { return srgb_table()[code]; }

std::uint8_t linear_to_srgb8(float linear) {
  if (!(linear > 0.0f)) return 0;
  const auto& t = srgb_thresholds();
  return std::uint8_t(std::upper_bound(t.begin(), t.end(), linear) - t.begin());
}

std::vector<float> box_downsample(const std::vector<float>& src, int w, int h, int nw, int nh) {
  const auto tx = box_taps(w, nw), ty = box_taps(h, nh);
  std::vector<float> rows(std::size_t(nw) * h * 4, 0.0f);  // horizontal pass
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < nw; ++x) {
      const Taps& t = tx[std::size_t(x)];
      float acc[4] = {0, 0, 0, 0};
      for (std::size_t k = 0; k < t.w.size(); ++k) {
        const float* p = &src[(std::size_t(y) * w + std::size_t(t.first) + k) * 4];
        for (int c = 0; c < 4; ++c) acc[c] += t.w[k] * p[c];
      }
      std::copy(acc, acc + 4, &rows[(std::size_t(y) * nw + x) * 4]);
    }
  std::vector<float> out(std::size_t(nw) * nh * 4, 0.0f);  // vertical pass
  for (int y = 0; y < nh; ++y) {
    const Taps& t = ty[std::size_t(y)];
    for (std::size_t k = 0; k < t.w.size(); ++k) {
      const float* row = &rows[(std::size_t(t.first) + k) * nw * 4];
      float* dst = &out[std::size_t(y) * nw * 4];
      for (int i = 0; i < nw * 4; ++i) dst[i] += t.w[k] * row[i];
    }
  }
  return out;
}

std::vector<std::uint32_t> build_mip_chain(const TextureImage& image) {
  if (!texture_image_valid(image)) return {};
  const int levels = texture_level_count(image.width, image.height);
  std::vector<std::uint32_t> out;
  out.reserve(texture_texel_count(image.width, image.height, levels));
  const std::size_t n0 = std::size_t(image.width) * image.height;
  for (std::size_t i = 0; i < n0; ++i) {
    const std::uint8_t* p = &image.rgba[i * 4];
    out.push_back(pack_rgba8(p[0], p[1], p[2], p[3]));
  }
  if (levels <= 1) return out;

  std::vector<float> cur(n0 * 4);
  for (std::size_t i = 0; i < n0; ++i)
    for (int c = 0; c < 4; ++c) {
      const std::uint8_t v = image.rgba[i * 4 + c];
      cur[i * 4 + c] = image.srgb && c < 3 ? srgb8_to_linear(v) : v / 255.0f;
    }
  int w = image.width, h = image.height;
  for (int k = 1; k < levels; ++k) {
    const int nw = std::max(1, w >> 1), nh = std::max(1, h >> 1);
    cur = box_downsample(cur, w, h, nw, nh);
    w = nw, h = nh;
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
      const float* p = &cur[i * 4];
      const auto enc = [&](int c) {
        return image.srgb && c < 3 ? linear_to_srgb8(p[c]) : linear_to_unorm8(p[c]);
      };
      out.push_back(pack_rgba8(enc(0), enc(1), enc(2), enc(3)));
    }
  }
  return out;
}

std::array<std::array<float, 3>, 2> texture_transform_rows(const api::TextureTransform& t) {
  if (!t.present) return {{{1, 0, 0}, {0, 1, 0}}};
  const double r = finite_or(t.rotation, 0.0f);
  const float c = float(std::cos(r)), s = float(std::sin(r));
  const float sx = finite_or(t.scale[0], 1.0f), sy = finite_or(t.scale[1], 1.0f);
  const float ox = finite_or(t.offset[0], 0.0f), oy = finite_or(t.offset[1], 0.0f);
  // T * R * S with R = [[c, s], [-s, c]] (the sample renderer's column-major (c, -s, s, c)).
  return {{{c * sx, s * sy, ox}, {-s * sx, c * sy, oy}}};
}

GpuTextureSlot make_texture_slot(const api::TextureRef& ref, api::TextureSlot slot,
                                 int texture_index) {
  GpuTextureSlot out{{1, 0, 0, 1}, {0, 1, 0, -1}};
  if (texture_index < 0) return out;
  const auto m = texture_transform_rows(ref.transform);
  const bool scaled = slot == api::TextureSlot::Normal || slot == api::TextureSlot::Occlusion ||
                      slot == api::TextureSlot::ClearcoatNormal;
  const float scale = scaled ? finite_or(ref.scale, 1.0f) : 1.0f;
  out.row0 = {m[0][0], m[0][1], m[0][2], scale};
  out.row1 = {m[1][0], m[1][1], m[1][2], float(texture_index)};
  return out;
}

TextureTables build_texture_tables(const RenderBatch& batch) {
  TextureTables tt;
  std::vector<bool> valid(batch.textures.size(), false);
  for (std::size_t i = 0; i < batch.textures.size(); ++i) {
    const TextureImage& img = batch.textures[i];
    GpuTexture g{};
    g.first_texel = std::int32_t(tt.texels.size());
    g.wrap_s = sanitize_wrap(img.wrap_s);
    g.wrap_t = sanitize_wrap(img.wrap_t);
    g.mag_filter = sanitize_filter(img.mag_filter, true);
    g.min_filter = sanitize_filter(img.min_filter, false);
    if (texture_image_valid(img)) {
      const auto chain = build_mip_chain(img);
      g.width = img.width, g.height = img.height;
      g.levels = texture_level_count(img.width, img.height);
      tt.texels.insert(tt.texels.end(), chain.begin(), chain.end());
      valid[i] = true;
    } else {  // keeps indices aligned; no slot points at it
      g.width = g.height = g.levels = 1;
      tt.texels.push_back(0xFFFFFFFFu);
    }
    tt.textures.push_back(g);
  }
  tt.slots.reserve(batch.jobs.size() * api::kTextureSlotCount);
  for (const SwatchJob& job : batch.jobs)
    for (int s = 0; s < api::kTextureSlotCount; ++s) {
      const api::TextureRef& ref = job.material.textures[std::size_t(s)];
      const bool bound = ref.texture >= 0 && std::size_t(ref.texture) < valid.size() &&
                         valid[std::size_t(ref.texture)];
      tt.slots.push_back(make_texture_slot(ref, api::TextureSlot(s), bound ? ref.texture : -1));
    }
  if (tt.textures.empty())
    tt.textures.push_back(GpuTexture{std::int32_t(tt.texels.size()), 1, 1, 1, kWrapRepeat,
                                     kWrapRepeat, kFilterLinear, kFilterLinearMipmapLinear});
  if (tt.texels.empty()) tt.texels.push_back(0xFFFFFFFFu);
  if (tt.slots.empty()) tt.slots.push_back(GpuTextureSlot{{1, 0, 0, 1}, {0, 1, 0, -1}});
  return tt;
}

}  // namespace swatchd::compute
