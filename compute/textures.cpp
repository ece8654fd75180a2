#include "compute/textures.hpp"

#include <algorithm>
#include <cmath>

#include "api/box_filter.hpp"
#include "api/srgb8.hpp"

namespace swatchd::compute {
namespace {

using api::box_taps;
using api::linear_to_srgb8;
using api::linear_to_unorm8;

int sanitize_filter(int f, bool mag) {
  if (f == kFilterNearest || f == kFilterLinear) return f;
  if (!mag && f >= kFilterNearestMipmapNearest && f <= kFilterLinearMipmapLinear) return f;
  return mag ? kFilterLinear : kFilterLinearMipmapLinear;
}

int sanitize_wrap(int w) {
  return w == kWrapClampToEdge || w == kWrapMirroredRepeat || w == kWrapRepeat ? w : kWrapRepeat;
}

float finite_or(float v, float fallback) {
  return std::isfinite(v) ? v : fallback;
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

std::vector<float> box_downsample(const std::vector<float>& src, int w, int h, int nw, int nh) {
  if (w == 2 * nw && h == 2 * nh) {  // the usual mip step: plain 2x2 means
    std::vector<float> out(std::size_t(nw) * nh * 4);
    for (int y = 0; y < nh; ++y) {
      const float* r0 = &src[std::size_t(2 * y) * w * 4];
      const float* r1 = r0 + std::size_t(w) * 4;
      float* d = &out[std::size_t(y) * nw * 4];
      for (int i = 0; i < nw * 4; ++i) {
        const int x = (i >> 2) * 8 + (i & 3);
        d[i] = 0.25f * ((r0[x] + r0[x + 4]) + (r1[x] + r1[x + 4]));
      }
    }
    return out;
  }
  const auto tx = box_taps(w, nw), ty = box_taps(h, nh);
  std::vector<float> rows(std::size_t(nw) * h * 4, 0.0f);  // horizontal pass
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < nw; ++x) {
      const api::BoxTaps& t = tx[std::size_t(x)];
      float acc[4] = {0, 0, 0, 0};
      for (std::size_t k = 0; k < t.w.size(); ++k) {
        const float* p = &src[(std::size_t(y) * w + std::size_t(t.first) + k) * 4];
        for (int c = 0; c < 4; ++c) acc[c] += t.w[k] * p[c];
      }
      std::copy(acc, acc + 4, &rows[(std::size_t(y) * nw + x) * 4]);
    }
  std::vector<float> out(std::size_t(nw) * nh * 4, 0.0f);  // vertical pass
  for (int y = 0; y < nh; ++y) {
    const api::BoxTaps& t = ty[std::size_t(y)];
    for (std::size_t k = 0; k < t.w.size(); ++k) {
      const float* row = &rows[(std::size_t(t.first) + k) * nw * 4];
      float* dst = &out[std::size_t(y) * nw * 4];
      for (int i = 0; i < nw * 4; ++i) dst[i] += t.w[k] * row[i];
    }
  }
  return out;
}

std::vector<std::uint32_t> build_mip_chain(const TextureImage& image) {
  std::vector<std::uint32_t> out;
  append_mip_chain(image, out);
  return out;
}

void append_mip_chain(const TextureImage& image, std::vector<std::uint32_t>& out) {
  if (!texture_image_valid(image)) return;
  const int levels = texture_level_count(image.width, image.height);
  out.reserve(out.size() + texture_texel_count(image.width, image.height, levels));
  const std::size_t n0 = std::size_t(image.width) * image.height;
  for (std::size_t i = 0; i < n0; ++i) {
    const std::uint8_t* p = &image.rgba[i * 4];
    out.push_back(pack_rgba8(p[0], p[1], p[2], p[3]));
  }
  if (levels <= 1) return;

  // Level 1 straight from the bytes (no float copy of level 0: its pages dominate otherwise).
  std::array<float, 256> unit{};
  for (int i = 0; i < 256; ++i) unit[std::size_t(i)] = float(i) / 255.0f;
  const std::array<float, 256>& colour = image.srgb ? api::srgb8_to_linear_table() : unit;
  int w = image.width, h = image.height;
  std::vector<float> cur;
  const int w1 = std::max(1, w >> 1), h1 = std::max(1, h >> 1);
  if (w == 2 * w1 && h == 2 * h1) {
    cur.resize(std::size_t(w1) * h1 * 4);
    for (int y = 0; y < h1; ++y) {
      const std::uint8_t* r0 = &image.rgba[std::size_t(2 * y) * w * 4];
      const std::uint8_t* r1 = r0 + std::size_t(w) * 4;
      float* d = &cur[std::size_t(y) * w1 * 4];
      for (int x = 0; x < w1; ++x)
        for (int c = 0; c < 4; ++c) {
          const auto& lut = c < 3 ? colour : unit;
          const int i = x * 8 + c;
          d[x * 4 + c] = 0.25f * ((lut[r0[i]] + lut[r0[i + 4]]) + (lut[r1[i]] + lut[r1[i + 4]]));
        }
    }
  } else {
    std::vector<float> level0(n0 * 4);
    for (std::size_t i = 0; i < n0 * 4; ++i) level0[i] = (i % 4 < 3 ? colour : unit)[image.rgba[i]];
    cur = box_downsample(level0, w, h, w1, h1);
  }
  for (int k = 1; k < levels; ++k) {
    if (k > 1) {
      const int nw = std::max(1, w >> 1), nh = std::max(1, h >> 1);
      cur = box_downsample(cur, w, h, nw, nh);
      w = nw, h = nh;
    } else {
      w = w1, h = h1;
    }
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
      const float* p = &cur[i * 4];
      out.push_back(image.srgb ? pack_rgba8(linear_to_srgb8(p[0]), linear_to_srgb8(p[1]),
                                            linear_to_srgb8(p[2]), linear_to_unorm8(p[3]))
                               : pack_rgba8(linear_to_unorm8(p[0]), linear_to_unorm8(p[1]),
                                            linear_to_unorm8(p[2]), linear_to_unorm8(p[3])));
    }
  }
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

TextureTables build_texture_tables(const RenderBatch& batch,
                                   const std::vector<std::size_t>& job_order) {
  TextureTables tt;
  std::vector<bool> valid(batch.textures.size(), false);
  std::size_t total = 0;
  for (const TextureImage& img : batch.textures)
    total +=
        texture_image_valid(img)
            ? texture_texel_count(img.width, img.height, texture_level_count(img.width, img.height))
            : 1;
  tt.texels.reserve(std::max<std::size_t>(total, 1));
  for (std::size_t i = 0; i < batch.textures.size(); ++i) {
    const TextureImage& img = batch.textures[i];
    GpuTexture g{};
    g.first_texel = std::int32_t(tt.texels.size());
    g.wrap_s = sanitize_wrap(img.wrap_s);
    g.wrap_t = sanitize_wrap(img.wrap_t);
    g.mag_filter = sanitize_filter(img.mag_filter, true);
    g.min_filter = sanitize_filter(img.min_filter, false);
    if (texture_image_valid(img)) {
      append_mip_chain(img, tt.texels);
      g.width = img.width, g.height = img.height;
      g.levels = texture_level_count(img.width, img.height);
      valid[i] = true;
    } else {  // keeps indices aligned; no slot points at it
      g.width = g.height = g.levels = 1;
      tt.texels.push_back(0xFFFFFFFFu);
    }
    tt.textures.push_back(g);
  }
  tt.slots.reserve(batch.jobs.size() * api::kTextureSlotCount);
  for (std::size_t i = 0; i < batch.jobs.size(); ++i) {
    const SwatchJob& job = batch.jobs[job_order.empty() ? i : job_order.at(i)];
    for (int s = 0; s < api::kTextureSlotCount; ++s) {
      const api::TextureRef& ref = job.material.textures[std::size_t(s)];
      const bool bound = ref.texture >= 0 && std::size_t(ref.texture) < valid.size() &&
                         valid[std::size_t(ref.texture)];
      tt.slots.push_back(make_texture_slot(ref, api::TextureSlot(s), bound ? ref.texture : -1));
    }
  }
  if (tt.textures.empty())
    tt.textures.push_back(GpuTexture{std::int32_t(tt.texels.size()), 1, 1, 1, kWrapRepeat,
                                     kWrapRepeat, kFilterLinear, kFilterLinearMipmapLinear});
  if (tt.texels.empty()) tt.texels.push_back(0xFFFFFFFFu);
  if (tt.slots.empty()) tt.slots.push_back(GpuTextureSlot{{1, 0, 0, 1}, {0, 1, 0, -1}});
  return tt;
}

}  // namespace swatchd::compute
