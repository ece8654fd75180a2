// compute/textures: mip chains, texel packing, slot matrices and the tables' layout (CPU only),
// and the GLSL slot numbering checked against api::TextureSlot at compile time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "api/gltf_upload.hpp"
#include "api/srgb8.hpp"
#include "compute/textures.hpp"

namespace glsl {
#include "compute/shaders/texture_slots.glsl"
}

namespace swatchd::compute {
namespace {

using api::linear_to_srgb8;
using api::srgb8_to_linear;
using api::TextureSlot;

// ---- the GLSL constants are api's -------------------------------------------------------------
static_assert(glsl::TEXTURE_SLOT_BASE_COLOR == int(TextureSlot::BaseColor));
static_assert(glsl::TEXTURE_SLOT_METALLIC_ROUGHNESS == int(TextureSlot::MetallicRoughness));
static_assert(glsl::TEXTURE_SLOT_NORMAL == int(TextureSlot::Normal));
static_assert(glsl::TEXTURE_SLOT_OCCLUSION == int(TextureSlot::Occlusion));
static_assert(glsl::TEXTURE_SLOT_EMISSIVE == int(TextureSlot::Emissive));
static_assert(glsl::TEXTURE_SLOT_SPECULAR == int(TextureSlot::Specular));
static_assert(glsl::TEXTURE_SLOT_SPECULAR_COLOR == int(TextureSlot::SpecularColor));
static_assert(glsl::TEXTURE_SLOT_TRANSMISSION == int(TextureSlot::Transmission));
static_assert(glsl::TEXTURE_SLOT_THICKNESS == int(TextureSlot::Thickness));
static_assert(glsl::TEXTURE_SLOT_CLEARCOAT == int(TextureSlot::Clearcoat));
static_assert(glsl::TEXTURE_SLOT_CLEARCOAT_ROUGHNESS == int(TextureSlot::ClearcoatRoughness));
static_assert(glsl::TEXTURE_SLOT_CLEARCOAT_NORMAL == int(TextureSlot::ClearcoatNormal));
static_assert(glsl::TEXTURE_SLOT_IRIDESCENCE == int(TextureSlot::Iridescence));
static_assert(glsl::TEXTURE_SLOT_IRIDESCENCE_THICKNESS == int(TextureSlot::IridescenceThickness));
static_assert(glsl::TEXTURE_SLOT_SHEEN_COLOR == int(TextureSlot::SheenColor));
static_assert(glsl::TEXTURE_SLOT_SHEEN_ROUGHNESS == int(TextureSlot::SheenRoughness));
static_assert(glsl::TEXTURE_SLOT_ANISOTROPY == int(TextureSlot::Anisotropy));
static_assert(glsl::TEXTURE_SLOT_ENUM_COUNT == api::kTextureSlotCount);
constexpr bool srgb_mask_matches() {
  for (int s = 0; s < api::kTextureSlotCount; ++s)
    if (bool((glsl::TEXTURE_SRGB_SLOT_MASK >> s) & 1) != api::texture_slot_is_srgb(TextureSlot(s)))
      return false;
  return true;
}
static_assert(srgb_mask_matches(), "TEXTURE_SRGB_SLOT_MASK must equal api::texture_slot_is_srgb");
static_assert(glsl::SAMPLER_NEAREST == kFilterNearest && glsl::SAMPLER_LINEAR == kFilterLinear);
static_assert(glsl::SAMPLER_NEAREST_MIPMAP_NEAREST == kFilterNearestMipmapNearest);
static_assert(glsl::SAMPLER_LINEAR_MIPMAP_NEAREST == kFilterLinearMipmapNearest);
static_assert(glsl::SAMPLER_NEAREST_MIPMAP_LINEAR == kFilterNearestMipmapLinear);
static_assert(glsl::SAMPLER_LINEAR_MIPMAP_LINEAR == kFilterLinearMipmapLinear);
static_assert(glsl::SAMPLER_CLAMP_TO_EDGE == kWrapClampToEdge);
static_assert(glsl::SAMPLER_MIRRORED_REPEAT == kWrapMirroredRepeat);
static_assert(glsl::SAMPLER_REPEAT == kWrapRepeat);
static_assert(kFilterLinear == api::SamplerSpec::kLinear &&
              kFilterNearest == api::SamplerSpec::kNearest &&
              kFilterLinearMipmapLinear == api::SamplerSpec::kLinearMipmapLinear &&
              kFilterNearestMipmapNearest == api::SamplerSpec::kNearestMipmapNearest &&
              kWrapClampToEdge == api::SamplerSpec::kClampToEdge &&
              kWrapMirroredRepeat == api::SamplerSpec::kMirroredRepeat &&
              kWrapRepeat == api::SamplerSpec::kRepeat);

TextureImage image(int w, int h, std::vector<std::uint8_t> rgba, bool srgb = false) {
  TextureImage t;
  t.width = w, t.height = h, t.rgba = std::move(rgba), t.srgb = srgb;
  return t;
}

// Appends one RGBA texel (push_back: GCC 12 warns falsely on insert of an initializer_list).
void push4(std::vector<std::uint8_t>& v, int r, int g, int b, int a) {
  for (int c : {r, g, b, a}) v.push_back(std::uint8_t(c));
}

// One channel value of texel i in a chain.
int channel(std::uint32_t word, int c) {
  return int((word >> (8 * c)) & 0xFF);
}

TEST(TextureMips, LevelCountsAndTexelCounts) {
  EXPECT_EQ(texture_level_count(0, 4), 0);
  EXPECT_EQ(texture_level_count(1, 1), 1);
  EXPECT_EQ(texture_level_count(2, 2), 2);
  EXPECT_EQ(texture_level_count(5, 3), 3);  // 5x3, 2x1, 1x1
  EXPECT_EQ(texture_level_count(8, 2), 4);  // 8x2, 4x1, 2x1, 1x1
  EXPECT_EQ(texture_level_count(1024, 512), 11);
  EXPECT_EQ(texture_level_count(1 << 20, 1), kTextureMaxLevels);
  EXPECT_EQ(texture_texel_count(5, 3, 3), 15u + 2u + 1u);
  EXPECT_EQ(texture_texel_count(8, 2, 4), 16u + 4u + 2u + 1u);
  EXPECT_EQ(build_mip_chain(image(5, 3, std::vector<std::uint8_t>(5 * 3 * 4, 9))).size(), 18u);
  EXPECT_EQ(build_mip_chain(image(8, 2, std::vector<std::uint8_t>(8 * 2 * 4, 9))).size(), 23u);
  EXPECT_TRUE(build_mip_chain(image(2, 2, std::vector<std::uint8_t>(3))).empty());  // invalid
}

TEST(TextureMips, PacksRedInTheLowByte) {
  const auto chain = build_mip_chain(image(1, 1, {1, 2, 3, 4}));
  ASSERT_EQ(chain.size(), 1u);
  EXPECT_EQ(chain[0], 0x04030201u);
  EXPECT_EQ(pack_rgba8(0xAA, 0xBB, 0xCC, 0xDD), 0xDDCCBBAAu);
}

TEST(TextureMips, LinearDataAveragesTheCodes) {
  // 2x2: r = 0, 100, 200, 255; g constant; alpha 0 and 255.
  const auto chain = build_mip_chain(image(2, 2,
                                           {0, 50, 7, 0, 100, 50, 7, 255,  //
                                            200, 50, 7, 0, 255, 50, 7, 255}));
  ASSERT_EQ(chain.size(), 5u);
  EXPECT_EQ(channel(chain[4], 0), 139);  // (0 + 100 + 200 + 255) / 4 = 138.75
  EXPECT_EQ(channel(chain[4], 1), 50);
  EXPECT_EQ(channel(chain[4], 2), 7);
  EXPECT_EQ(channel(chain[4], 3), 128);  // 127.5: alpha is averaged, not used as a weight
}

TEST(TextureMips, ColourTexturesAverageInLinearLight) {
  // Black and white: linear light 0.5 is sRGB code 188 (0.7354 * 255 = 187.5); alpha stays
  // linear (0 and 255 -> 128). As data, the same codes average to 128.
  const std::vector<std::uint8_t> px = {0, 0, 0, 0, 255, 255, 255, 255};
  const auto srgb = build_mip_chain(image(2, 1, px, true));
  const auto lin = build_mip_chain(image(2, 1, px, false));
  ASSERT_EQ(srgb.size(), 3u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(channel(srgb[2], c), 188) << c;
    EXPECT_EQ(channel(lin[2], c), 128) << c;
  }
  EXPECT_EQ(channel(srgb[2], 3), 128);
  // Level 0 is stored as given.
  EXPECT_EQ(srgb[0], 0u);
  EXPECT_EQ(srgb[1], 0xFFFFFFFFu);
}

TEST(TextureMips, OddSizesUseExactAreaWeights) {
  // 5x1 -> 2x1 covers 2.5 source texels each: (a + b + c/2) / 2.5 and (c/2 + d + e) / 2.5.
  std::vector<std::uint8_t> px;
  for (int v : {0, 50, 100, 150, 200}) push4(px, v, 0, 0, 255);
  const auto chain = build_mip_chain(image(5, 1, px));
  ASSERT_EQ(chain.size(), 5u + 2u + 1u);
  EXPECT_EQ(channel(chain[5], 0), 40);
  EXPECT_EQ(channel(chain[6], 0), 160);
  EXPECT_EQ(channel(chain[7], 0), 100);  // from the float level (40, 160), not re-quantised codes
  EXPECT_EQ(channel(chain[7], 3), 255);
  // 3x3 -> 1x1 is the plain mean of all nine.
  std::vector<std::uint8_t> nine;
  for (int i = 0; i < 9; ++i) push4(nine, i * 20, 0, 0, 255);
  const auto c9 = build_mip_chain(image(3, 3, nine));
  ASSERT_EQ(c9.size(), 10u);
  EXPECT_EQ(channel(c9[9], 0), 80);
}

TEST(TextureMips, BoxDownsampleKeepsTheMean) {
  std::vector<float> src(7 * 5 * 4);
  double sum = 0;
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = float((i * 37) % 101) / 100.0f;
  for (std::size_t i = 0; i < src.size(); i += 4) sum += src[i];
  const auto out = box_downsample(src, 7, 5, 3, 2);
  double out_sum = 0;
  for (std::size_t i = 0; i < out.size(); i += 4) out_sum += out[i];
  EXPECT_NEAR(out_sum / 6.0, sum / 35.0, 1e-5);
}

TEST(TextureSrgb, EveryCodeRoundTrips) {
  for (int c = 0; c < 256; ++c)
    EXPECT_EQ(int(linear_to_srgb8(srgb8_to_linear(std::uint8_t(c)))), c) << c;
  EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(linear_to_srgb8(-1.0f), 0);
  EXPECT_EQ(linear_to_srgb8(2.0f), 255);
  EXPECT_NEAR(srgb8_to_linear(10), 10 / 255.0 / 12.92, 1e-7);  // the linear segment
  EXPECT_NEAR(srgb8_to_linear(128), 0.2158605, 1e-6);
}

// ---- slot matrices ------------------------------------------------------------------------------

// The Khronos sample renderer, literally: gl-matrix mat3 (column-major), uvMatrix = T * R * S
// with R = fromValues(c, -s, 0,  s, c, 0,  0, 0, 1).
struct Mat3 {
  double m[9];  // column-major
};
Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a.m[k * 3 + row] * b.m[col * 3 + k];
      r.m[col * 3 + row] = s;
    }
  return r;
}
std::array<double, 2> sample_renderer_uv(const api::TextureTransform& t, double u, double v) {
  const double c = std::cos(t.rotation), s = std::sin(t.rotation);
  const Mat3 rot{{c, -s, 0, s, c, 0, 0, 0, 1}};
  const Mat3 scale{{t.scale[0], 0, 0, 0, t.scale[1], 0, 0, 0, 1}};
  const Mat3 trans{{1, 0, 0, 0, 1, 0, t.offset[0], t.offset[1], 1}};
  const Mat3 m = mul(mul(trans, rot), scale);
  return {m.m[0] * u + m.m[3] * v + m.m[6], m.m[1] * u + m.m[4] * v + m.m[7]};
}
std::array<double, 2> apply(const GpuTextureSlot& s, double u, double v) {
  return {s.row0[0] * u + s.row0[1] * v + s.row0[2], s.row1[0] * u + s.row1[1] * v + s.row1[2]};
}

TEST(TextureSlots, IdentityWithoutATransform) {
  api::TextureRef ref;
  ref.texture = 3;
  const auto s = make_texture_slot(ref, TextureSlot::BaseColor, 7);
  EXPECT_EQ(s.row0, (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(s.row1, (std::array<float, 4>{0, 1, 0, 7}));
  const auto unbound = make_texture_slot(ref, TextureSlot::BaseColor, -1);
  EXPECT_EQ(unbound.row0, (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(unbound.row1, (std::array<float, 4>{0, 1, 0, -1}));
}

TEST(TextureSlots, RotationFollowsTheSampleRenderer) {
  api::TextureRef ref;
  ref.texture = 0;
  ref.transform.present = true;
  ref.transform.rotation = float(M_PI / 2);
  const auto s = make_texture_slot(ref, TextureSlot::BaseColor, 0);
  const auto p = apply(s, 1, 0);
  const auto sr = sample_renderer_uv(ref.transform, 1, 0);
  EXPECT_NEAR(p[0], 0.0, 1e-6);
  EXPECT_NEAR(p[1], -1.0, 1e-6);  // (1, 0) -> (0, -1): counter-clockwise in the y-down UV space
  EXPECT_NEAR(p[0], sr[0], 1e-6);
  EXPECT_NEAR(p[1], sr[1], 1e-6);
}

TEST(TextureSlots, FullTransformMatchesTheSampleRenderer) {
  api::TextureRef ref;
  ref.texture = 0;
  ref.transform = {
      {0.25f, -0.5f}, 0.392699f, {1.5f, 2.0f}, -1, true};  // TextureTransformTest's angle
  const auto s = make_texture_slot(ref, TextureSlot::Emissive, 2);
  for (auto [u, v] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {0.3, 0.7}, {-2.0, 5.5}}) {
    const auto p = apply(s, u, v);
    const auto sr = sample_renderer_uv(ref.transform, u, v);
    EXPECT_NEAR(p[0], sr[0], 1e-5) << u << "," << v;
    EXPECT_NEAR(p[1], sr[1], 1e-5) << u << "," << v;
  }
}

TEST(TextureSlots, TexCoordOverrideLeavesTheMatrixAlone) {
  // The sphere has one UV set: TEXCOORD_1 (or the extension's texCoord override) samples it too.
  api::TextureRef a, b;
  a.texture = b.texture = 0;
  a.transform = {{0.1f, 0.2f}, 0.3f, {2.0f, 3.0f}, -1, true};
  b.transform = a.transform;
  b.transform.tex_coord = 1;
  b.tex_coord = 1;
  const auto sa = make_texture_slot(a, TextureSlot::BaseColor, 0);
  const auto sb = make_texture_slot(b, TextureSlot::BaseColor, 0);
  EXPECT_EQ(sa.row0, sb.row0);
  EXPECT_EQ(sa.row1, sb.row1);
}

TEST(TextureSlots, NonFiniteTransformFallsBackPerComponent) {
  api::TextureTransform t{{NAN, 0.5f}, INFINITY, {NAN, 2.0f}, -1, true};
  const auto m = texture_transform_rows(t);
  EXPECT_EQ(m[0], (std::array<float, 3>{1, 0, 0}));
  EXPECT_EQ(m[1], (std::array<float, 3>{0, 2, 0.5f}));
}

TEST(TextureSlots, ScaleOnlyForNormalOcclusionAndClearcoatNormal) {
  api::TextureRef ref;
  ref.texture = 0;
  ref.scale = 0.25f;
  EXPECT_EQ(make_texture_slot(ref, TextureSlot::Normal, 0).row0[3], 0.25f);
  EXPECT_EQ(make_texture_slot(ref, TextureSlot::Occlusion, 0).row0[3], 0.25f);
  EXPECT_EQ(make_texture_slot(ref, TextureSlot::ClearcoatNormal, 0).row0[3], 0.25f);
  EXPECT_EQ(make_texture_slot(ref, TextureSlot::BaseColor, 0).row0[3], 1.0f);
  EXPECT_EQ(make_texture_slot(ref, TextureSlot::Clearcoat, 0).row0[3], 1.0f);
}

// ---- the tables ---------------------------------------------------------------------------------

TEST(TextureTables, AnEmptyBatchStillBindsOneElementEach) {
  const auto tt = build_texture_tables(RenderBatch{});
  ASSERT_EQ(tt.texels.size(), 1u);
  ASSERT_EQ(tt.textures.size(), 1u);
  ASSERT_EQ(tt.slots.size(), 1u);
  EXPECT_EQ(tt.slots[0].row1[3], -1.0f);
  EXPECT_EQ(tt.textures[0].width, 1);
  EXPECT_EQ(tt.textures[0].first_texel, 0);

  RenderBatch jobs_only;  // jobs without textures: every slot unbound, one white texel
  jobs_only.jobs.resize(2);
  const auto t2 = build_texture_tables(jobs_only);
  EXPECT_EQ(t2.slots.size(), 2u * api::kTextureSlotCount);
  EXPECT_EQ(t2.texels.size(), 1u);
  EXPECT_EQ(t2.textures.size(), 1u);
  for (const auto& s : t2.slots) EXPECT_EQ(s.row1[3], -1.0f);
}

TEST(TextureTables, LayoutSamplersAndSlots) {
  RenderBatch b;
  b.textures.push_back(image(2, 2, std::vector<std::uint8_t>(16, 10)));
  b.textures.back().wrap_s = 12345;     // not a glTF code: REPEAT
  b.textures.back().min_filter = 9729;  // LINEAR (no mipmaps) is kept
  b.textures.push_back(image(3, 1, std::vector<std::uint8_t>(12, 20), true));
  b.textures.back().wrap_t = kWrapMirroredRepeat;
  b.textures.back().mag_filter = 9987;  // not a magnification filter: LINEAR
  b.textures.push_back(image(4, 4, std::vector<std::uint8_t>(5)));  // invalid: no slot binds it
  b.jobs.resize(2);
  auto& m0 = b.jobs[0].material;
  m0.texture(TextureSlot::BaseColor).texture = 1;
  m0.texture(TextureSlot::Normal).texture = 0;
  m0.texture(TextureSlot::Normal).scale = 0.5f;
  auto& m1 = b.jobs[1].material;
  m1.texture(TextureSlot::Occlusion).texture = 5;  // out of range
  m1.texture(TextureSlot::Emissive).texture = 2;   // the invalid image
  m1.texture(TextureSlot::SheenColor).texture = 0;

  const auto tt = build_texture_tables(b);
  ASSERT_EQ(tt.textures.size(), 3u);
  EXPECT_EQ(tt.textures[0].first_texel, 0);
  EXPECT_EQ(tt.textures[0].levels, 2);
  EXPECT_EQ(tt.textures[0].wrap_s, kWrapRepeat);
  EXPECT_EQ(tt.textures[0].min_filter, kFilterLinear);
  EXPECT_EQ(tt.textures[1].first_texel, 5);  // 4 + 1 texels of texture 0
  EXPECT_EQ(tt.textures[1].width, 3);
  EXPECT_EQ(tt.textures[1].height, 1);
  EXPECT_EQ(tt.textures[1].levels, 2);
  EXPECT_EQ(tt.textures[1].wrap_t, kWrapMirroredRepeat);
  EXPECT_EQ(tt.textures[1].mag_filter, kFilterLinear);
  EXPECT_EQ(tt.textures[2].first_texel, 9);  // 3 + 1 texels of texture 1
  EXPECT_EQ(tt.texels.size(), 10u);
  EXPECT_EQ(tt.texels[0], 0x0A0A0A0Au);
  EXPECT_EQ(tt.texels[5], 0x14141414u);

  ASSERT_EQ(tt.slots.size(), 2u * api::kTextureSlotCount);
  const auto slot = [&](int job, TextureSlot s) {
    return tt.slots[job * api::kTextureSlotCount + int(s)];
  };
  EXPECT_EQ(slot(0, TextureSlot::BaseColor).row1[3], 1.0f);
  EXPECT_EQ(slot(0, TextureSlot::Normal).row1[3], 0.0f);
  EXPECT_EQ(slot(0, TextureSlot::Normal).row0[3], 0.5f);
  EXPECT_EQ(slot(0, TextureSlot::Emissive).row1[3], -1.0f);
  EXPECT_EQ(slot(1, TextureSlot::Occlusion).row1[3], -1.0f);
  EXPECT_EQ(slot(1, TextureSlot::Emissive).row1[3], -1.0f);
  EXPECT_EQ(slot(1, TextureSlot::SheenColor).row1[3], 0.0f);
}

}  // namespace
}  // namespace swatchd::compute
