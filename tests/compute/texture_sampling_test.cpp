// textures.glsl on lavapipe, through its own probe kernel (compute/shaders/texture_probe.comp):
// wraps, nearest vs bilinear, mip selection, trilinear blending, sRGB decoding, the transform,
// hostile uvs, and the sphere's UV, tangent frame, footprint and normal perturbation, each
// against a CPU reference written from the OpenGL / glTF rules (double precision, raw integer
// wrapping, no range reduction).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "compute/textures.hpp"
#include "compute/vulkan_device.hpp"
#include "tests/compute/probe_device.hpp"

namespace swatchd::compute {
namespace {

using api::TextureSlot;
using V4 = std::array<double, 4>;

struct ProbeQuery {
  std::array<float, 4> a{}, b{};
  std::array<std::int32_t, 4> c{};
};
static_assert(sizeof(ProbeQuery) == 48);

Device& device() {
  return probe_device();
}

template <class T>
std::unique_ptr<Buffer> upload(const std::vector<T>& v) {
  auto b = device().create_buffer(std::max<std::size_t>(v.size() * sizeof(T), 16));
  if (!b) throw std::runtime_error(b.error().detail);
  if (!v.empty()) std::memcpy((*b)->data(), v.data(), v.size() * sizeof(T));
  return std::move(*b);
}

// Runs the queries; two vec4 per query.
std::vector<std::array<float, 4>> probe(const TextureTables& tt, const std::vector<ProbeQuery>& q) {
  constexpr Workgroup kWorkgroup{64, 1};
  auto kernel = device().kernel("texture_probe.comp", {}, {kWorkgroup, sizeof(std::int32_t), {}});
  if (!kernel) throw std::runtime_error(kernel.error().detail);
  auto b0 = upload(tt.textures), b1 = upload(tt.texels), b2 = upload(tt.slots), b3 = upload(q);
  auto out = device().create_buffer(q.size() * 32);
  if (!out) throw std::runtime_error(out.error().detail);
  const std::int32_t count = std::int32_t(q.size());
  Dispatch d{*kernel,
             {{Binding::TextureTable, b0.get()},
              {Binding::Texels, b1.get()},
              {Binding::MaterialSlots, b2.get()},
              {Binding::ProbeQueries, b3.get()},
              {Binding::ProbeResults, out->get()}},
             push_bytes(count),
             groups_for(q.size(), kWorkgroup.x),
             1,
             1};
  if (auto st = device().run({d}); !st) throw std::runtime_error(st.error().detail);
  std::vector<std::array<float, 4>> r(q.size() * 2);
  std::memcpy(r.data(), (*out)->data(), r.size() * 16);
  return r;
}

ProbeQuery sample_query(int job, TextureSlot slot, double u, double v, double footprint) {
  ProbeQuery q;
  q.a = {float(u), float(v), float(footprint), 0};
  q.c = {0, job, int(slot), 0};
  return q;
}

// ---- the CPU reference --------------------------------------------------------------------------

double srgb_decode(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

long long floor_mod(long long a, long long n) {
  return ((a % n) + n) % n;
}

// OpenGL 4.6, 8.14.2: wrapping of integer texel coordinates.
long long wrap(long long i, long long size, int mode) {
  if (mode == kWrapClampToEdge) return std::clamp(i, 0ll, size - 1);
  if (mode == kWrapMirroredRepeat) {
    const long long m = floor_mod(i, 2 * size) - size;
    const long long mirror = m >= 0 ? m : -(1 + m);
    return size - 1 - mirror;
  }
  return floor_mod(i, size);
}

struct Reference {
  const TextureTables& tt;

  V4 texel(const GpuTexture& g, int level, long long x, long long y, bool srgb) const {
    long long off = g.first_texel;
    for (int k = 0; k < level; ++k) off += std::max(1, g.width >> k) * std::max(1, g.height >> k);
    const int w = std::max(1, g.width >> level), h = std::max(1, g.height >> level);
    x = wrap(x, w, g.wrap_s), y = wrap(y, h, g.wrap_t);
    const std::uint32_t word = tt.texels.at(std::size_t(off + y * w + x));
    V4 c;
    for (int i = 0; i < 4; ++i) c[std::size_t(i)] = ((word >> (8 * i)) & 0xFF) / 255.0;
    if (srgb)
      for (int i = 0; i < 3; ++i) c[std::size_t(i)] = srgb_decode(c[std::size_t(i)]);
    return c;
  }

  V4 level_sample(const GpuTexture& g, int level, double u, double v, bool bilinear,
                  bool srgb) const {
    const int w = std::max(1, g.width >> level), h = std::max(1, g.height >> level);
    if (!bilinear)
      return texel(g, level, (long long)std::floor(u * w), (long long)std::floor(v * h), srgb);
    const double x = u * w - 0.5, y = v * h - 0.5;
    const long long x0 = (long long)std::floor(x), y0 = (long long)std::floor(y);
    const double fx = x - x0, fy = y - y0;
    V4 out;
    const V4 c00 = texel(g, level, x0, y0, srgb), c10 = texel(g, level, x0 + 1, y0, srgb);
    const V4 c01 = texel(g, level, x0, y0 + 1, srgb), c11 = texel(g, level, x0 + 1, y0 + 1, srgb);
    for (std::size_t i = 0; i < 4; ++i)
      out[i] =
          (1 - fy) * ((1 - fx) * c00[i] + fx * c10[i]) + fy * ((1 - fx) * c01[i] + fx * c11[i]);
    return out;
  }

  V4 sample(int job, TextureSlot slot, double u, double v, double footprint) const {
    const GpuTextureSlot& s = tt.slots.at(std::size_t(job * api::kTextureSlotCount + int(slot)));
    if (s.row1[3] < 0) return {1, 1, 1, 1};
    const GpuTexture& g = tt.textures.at(std::size_t(s.row1[3]));
    const bool srgb = api::texture_slot_is_srgb(slot);
    const auto sane = [](double x) {
      if (std::isnan(x)) return 0.0;
      return std::clamp(x, -1e6, 1e6);
    };
    u = sane(u), v = sane(v);
    const double su = sane(s.row0[0] * u + s.row0[1] * v + s.row0[2]);
    const double sv = sane(s.row1[0] * u + s.row1[1] * v + s.row1[2]);
    const double stretch =
        std::max(std::hypot(s.row0[0], s.row1[0]), std::hypot(s.row0[1], s.row1[1]));
    const double rho = (std::isnan(footprint) ? 0.0 : std::max(footprint, 0.0)) * stretch *
                       std::max(g.width, g.height);
    const double lambda = std::log2(std::max(rho, 1e-20));
    const double lod = std::clamp(lambda, 0.0, double(g.levels - 1));
    if (lambda <= 0) return level_sample(g, 0, su, sv, g.mag_filter != kFilterNearest, srgb);
    const int mf = g.min_filter;
    const bool bilinear =
        mf == kFilterLinear || mf == kFilterLinearMipmapNearest || mf == kFilterLinearMipmapLinear;
    if (mf == kFilterNearest || mf == kFilterLinear)
      return level_sample(g, 0, su, sv, bilinear, srgb);
    if (mf == kFilterNearestMipmapNearest || mf == kFilterLinearMipmapNearest) {
      const int d = std::clamp(int(std::ceil(lod + 0.5)) - 1, 0, g.levels - 1);
      return level_sample(g, d, su, sv, bilinear, srgb);
    }
    const int lo = int(std::floor(lod)), hi = std::min(lo + 1, g.levels - 1);
    const double f = lod - lo;
    const V4 a = level_sample(g, lo, su, sv, bilinear, srgb);
    const V4 b = level_sample(g, hi, su, sv, bilinear, srgb);
    V4 out;
    for (std::size_t i = 0; i < 4; ++i) out[i] = (1 - f) * a[i] + f * b[i];
    return out;
  }
};

// Pseudo-random texels (fixed seed): neighbouring texels differ, so any wrong fetch shows.
TextureImage noise_image(int w, int h, std::uint32_t seed) {
  TextureImage t;
  t.width = w, t.height = h;
  t.rgba.resize(std::size_t(w) * h * 4);
  std::uint32_t s = seed;
  for (auto& c : t.rgba) {
    s = s * 1664525u + 1013904223u;
    c = std::uint8_t(s >> 24);
  }
  return t;
}

struct Case {
  int min_filter, mag_filter, wrap_s, wrap_t;
};

class TextureSampling : public ::testing::Test {
 protected:
  // One job per sampler case; each samples the same 8x4 noise texture (own copy, own sampler)
  // in BaseColor (sRGB) and MetallicRoughness (linear); job 0 also has a transform on Emissive.
  void SetUp() override {
    const std::vector<Case> cases = {
        {kFilterNearest, kFilterNearest, kWrapRepeat, kWrapRepeat},
        {kFilterLinear, kFilterLinear, kWrapClampToEdge, kWrapClampToEdge},
        {kFilterNearestMipmapNearest, kFilterNearest, kWrapMirroredRepeat, kWrapMirroredRepeat},
        {kFilterLinearMipmapNearest, kFilterLinear, kWrapRepeat, kWrapMirroredRepeat},
        {kFilterNearestMipmapLinear, kFilterNearest, kWrapClampToEdge, kWrapRepeat},
        {kFilterLinearMipmapLinear, kFilterLinear, kWrapMirroredRepeat, kWrapClampToEdge},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
      for (bool srgb : {true, false}) {
        TextureImage t = noise_image(8, 4, 12345u);
        t.min_filter = cases[i].min_filter, t.mag_filter = cases[i].mag_filter;
        t.wrap_s = cases[i].wrap_s, t.wrap_t = cases[i].wrap_t;
        t.srgb = srgb;
        batch.textures.push_back(std::move(t));
      }
      SwatchJob job;
      job.material.texture(TextureSlot::BaseColor).texture = int(2 * i);
      job.material.texture(TextureSlot::MetallicRoughness).texture = int(2 * i + 1);
      if (i == 0) {
        auto& e = job.material.texture(TextureSlot::Emissive);
        e.texture = int(2 * i);
        e.transform = {{0.3f, -0.2f}, 0.5f, {2.0f, 0.75f}, -1, true};
      }
      batch.jobs.push_back(std::move(job));
    }
    tt = build_texture_tables(batch);
  }
  RenderBatch batch;
  TextureTables tt;
};

TEST_F(TextureSampling, MatchesTheReferenceForEveryFilterWrapAndLevel) {
  const Reference ref{tt};
  std::vector<ProbeQuery> q;
  struct Expect {
    V4 v;
    std::string what;
  };
  std::vector<Expect> expect;
  // uv spread over [-1.4, 2.6] avoiding texel edges; footprints giving lambda ~ -inf, -1.3,
  // 0.3, 0.8, 1.3, 1.8, 2.6 and beyond the last level (size 8: rho = footprint * 8).
  const double footprints[] = {0.0, 0.05, 0.1539, 0.2177, 0.3078, 0.4353, 0.7579, 10.0};
  const TextureSlot slots[] = {TextureSlot::BaseColor, TextureSlot::MetallicRoughness,
                               TextureSlot::Emissive};
  for (int job = 0; job < int(batch.jobs.size()); ++job)
    for (TextureSlot slot : slots)
      for (double fp : footprints)
        for (int k = 0; k < 12; ++k) {
          const double u = -1.4 + 0.3337 * k + 0.0113 * job, v = 2.6 - 0.3171 * k;
          q.push_back(sample_query(job, slot, u, v, fp));
          expect.push_back({ref.sample(job, slot, u, v, fp),
                            "job " + std::to_string(job) + " slot " + std::to_string(int(slot)) +
                                " uv " + std::to_string(u) + "," + std::to_string(v) + " fp " +
                                std::to_string(fp)});
        }
  const auto r = probe(tt, q);
  int bad = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    for (std::size_t c = 0; c < 4; ++c)
      if (!(std::abs(r[2 * i][c] - expect[i].v[c]) < 2e-4) && bad++ < 20)
        ADD_FAILURE() << expect[i].what << " channel " << c << ": gpu " << r[2 * i][c]
                      << " reference " << expect[i].v[c];
  EXPECT_EQ(bad, 0) << "of " << q.size() * 4;
}

TEST_F(TextureSampling, DecodesSrgbOnlyInColourSlotsAndNeverAlpha) {
  // Nearest, level 0, texel (1, 1) of the same noise: BaseColor decodes rgb, MetallicRoughness not.
  const TextureImage img = noise_image(8, 4, 12345u);
  const std::uint8_t* px = &img.rgba[(1 * 8 + 1) * 4];
  const auto r = probe(tt, {sample_query(0, TextureSlot::BaseColor, 1.5 / 8, 1.5 / 4, 0),
                            sample_query(0, TextureSlot::MetallicRoughness, 1.5 / 8, 1.5 / 4, 0)});
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(r[0][c], srgb_decode(px[c] / 255.0), 1e-5) << c;
    EXPECT_NEAR(r[2][c], px[c] / 255.0, 1e-6) << c;
  }
  EXPECT_NEAR(r[0][3], px[3] / 255.0, 1e-6);
  EXPECT_NEAR(r[2][3], px[3] / 255.0, 1e-6);
}

TEST_F(TextureSampling, UnboundSlotsAndHostileInputsStayFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  std::vector<ProbeQuery> q = {
      sample_query(0, TextureSlot::Normal, 0.3, 0.3, 0.01),   // unbound -> 1
      sample_query(99, TextureSlot::BaseColor, 0.3, 0.3, 0),  // job out of range -> 1
  };
  const std::vector<std::array<float, 3>> hostile = {{nan, 0.25f, 0.0f},    {inf, -inf, 0.0f},
                                                     {1e30f, -1e30f, 0.5f}, {0.3f, 0.7f, nan},
                                                     {0.3f, 0.7f, inf},     {0.3f, 0.7f, -1.0f}};
  for (int job = 0; job < int(batch.jobs.size()); ++job)
    for (const auto& h : hostile) {
      ProbeQuery p = sample_query(job, TextureSlot::BaseColor, 0, 0, 0);
      p.a = {h[0], h[1], h[2], 0};
      q.push_back(p);
    }
  const auto r = probe(tt, q);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(r[0][c], 1.0f);
    EXPECT_EQ(r[2][c], 1.0f);
  }
  for (std::size_t i = 2; i < q.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      EXPECT_TRUE(std::isfinite(r[2 * i][c])) << i;
      EXPECT_GE(r[2 * i][c], 0.0f);
      EXPECT_LE(r[2 * i][c], 1.0f);
    }
  // NaN u reads as u = 0 (same as the query with u = 0 exactly).
  const auto z = probe(tt, {sample_query(1, TextureSlot::BaseColor, 0.0, 0.25, 0.0)});
  const auto n = probe(tt, {[&] {
                         ProbeQuery p = sample_query(1, TextureSlot::BaseColor, 0, 0.25, 0);
                         p.a[0] = nan;
                         return p;
                       }()});
  for (int c = 0; c < 4; ++c) EXPECT_EQ(n[0][c], z[0][c]);
}

TEST_F(TextureSampling, ANonSquareTextureWalksItsLevels) {
  // 8x2 -> 4x1 -> 2x1 -> 1x1: each level constant, so the sampled value names the level.
  RenderBatch b;
  TextureImage t;
  t.width = 8, t.height = 2;
  t.rgba.assign(8 * 2 * 4, 200);
  t.min_filter = kFilterNearestMipmapNearest;
  b.textures.push_back(t);
  b.jobs.resize(1);
  b.jobs[0].material.texture(TextureSlot::Occlusion).texture = 0;
  TextureTables t8 = build_texture_tables(b);
  // Overwrite each level with its index * 40 so the level read is visible.
  ASSERT_EQ(t8.textures[0].levels, 4);
  std::size_t off = 0;
  for (int k = 0; k < 4; ++k) {
    const std::size_t n = std::size_t(std::max(1, 8 >> k)) * std::max(1, 2 >> k);
    for (std::size_t i = 0; i < n; ++i)
      t8.texels[off + i] = pack_rgba8(std::uint8_t(40 * k), 0, 0, 255);
    off += n;
  }
  std::vector<ProbeQuery> q;
  const double fps[] = {0.0, 0.2, 0.3,
                        0.6, 1.2, 50.0};  // rho = 8 fp: levels 0, 1(1.6 -> 1), 1, 2, 3, 3
  const int expect_level[] = {0, 1, 1, 2, 3, 3};
  for (double fp : fps) q.push_back(sample_query(0, TextureSlot::Occlusion, 0.41, 0.63, fp));
  const auto r = probe(t8, q);
  for (std::size_t i = 0; i < q.size(); ++i)
    EXPECT_NEAR(r[2 * i][0], 40 * expect_level[i] / 255.0, 1e-6) << "footprint " << fps[i];
}

// ---- the sphere
// -----------------------------------------------------------------------------------

std::array<double, 2> cpu_uv(double x, double y, double z) {
  return {0.5 + std::atan2(x, z) / (2 * M_PI), std::acos(std::clamp(y, -1.0, 1.0)) / M_PI};
}

ProbeQuery vec_query(int mode, std::array<double, 3> a, std::array<double, 4> b = {0, 0, 0, 0}) {
  ProbeQuery q;
  q.a = {float(a[0]), float(a[1]), float(a[2]), 0};
  q.b = {float(b[0]), float(b[1]), float(b[2]), float(b[3])};
  q.c = {mode, 0, 0, 0};
  return q;
}

std::array<double, 3> unit(double x, double y, double z) {
  const double l = std::sqrt(x * x + y * y + z * z);
  return {x / l, y / l, z / l};
}

TEST_F(TextureSampling, SphereUvFacesTheCameraAndStartsAtTheNorthPole) {
  const std::vector<std::array<double, 3>> pts = {{0, 0, 1},
                                                  {1, 0, 0},
                                                  {-1, 0, 0},
                                                  {0, 1, 0},
                                                  {0, -1, 0},
                                                  unit(0.3, 0.5, 0.8),
                                                  unit(-0.7, -0.2, 0.1),
                                                  unit(0.2, 0.9, -0.4)};
  std::vector<ProbeQuery> q;
  for (const auto& p : pts) q.push_back(vec_query(1, p));
  const auto r = probe(tt, q);
  EXPECT_NEAR(r[0][0], 0.5, 1e-6);  // front
  EXPECT_NEAR(r[0][1], 0.5, 1e-6);
  EXPECT_NEAR(r[2][0], 0.75, 1e-6);  // +X: east of the front
  EXPECT_NEAR(r[4][0], 0.25, 1e-6);
  EXPECT_NEAR(r[6][1], 0.0, 1e-6);  // north pole, v = 0 (u = 0.5 by convention)
  EXPECT_NEAR(r[6][0], 0.5, 1e-6);
  EXPECT_NEAR(r[8][1], 1.0, 1e-6);
  for (std::size_t i = 5; i < pts.size(); ++i) {
    const auto e = cpu_uv(pts[i][0], pts[i][1], pts[i][2]);
    EXPECT_NEAR(r[2 * i][0], e[0], 3e-6) << i;
    EXPECT_NEAR(r[2 * i][1], e[1], 3e-6) << i;
  }
}

TEST_F(TextureSampling, TangentFrameIsEastAndNorthAndSurvivesThePoles) {
  std::vector<std::array<double, 3>> pts = {{0, 0, 1}, {0, 1, 0}, {0, -1, 0}, unit(1e-8, 1, 0)};
  for (int i = 0; i < 20; ++i)
    pts.push_back(unit(std::sin(i * 1.7), std::cos(i * 0.9) * 0.95, std::cos(i * 2.3)));
  std::vector<ProbeQuery> q;
  for (const auto& p : pts) q.push_back(vec_query(2, p));
  const auto r = probe(tt, q);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& n = pts[i];
    const auto& t = r[2 * i];
    const auto& b = r[2 * i + 1];
    const double tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
    const double bn = b[0] * n[0] + b[1] * n[1] + b[2] * n[2];
    const double tb = t[0] * b[0] + t[1] * b[1] + t[2] * b[2];
    EXPECT_NEAR(std::hypot(t[0], t[1], t[2]), 1.0, 1e-5) << i;
    EXPECT_NEAR(std::hypot(b[0], b[1], b[2]), 1.0, 1e-5) << i;
    EXPECT_NEAR(tn, 0.0, 1e-5) << i;
    EXPECT_NEAR(bn, 0.0, 1e-5) << i;
    EXPECT_NEAR(tb, 0.0, 1e-5) << i;
    if (std::hypot(n[0], n[2]) < 1e-3) continue;  // the poles: any frame
    // A small step along t increases u; along b decreases v (north).
    const double h = 1e-4;
    const auto uv0 = cpu_uv(n[0], n[1], n[2]);
    const auto ut = cpu_uv(n[0] + h * t[0], n[1] + h * t[1], n[2] + h * t[2]);
    const auto ub = cpu_uv(n[0] + h * b[0], n[1] + h * b[1], n[2] + h * b[2]);
    EXPECT_GT(ut[0] - uv0[0], 0.0) << i;
    EXPECT_NEAR(ut[1], uv0[1], 1e-6) << i;  // east keeps v
    EXPECT_LT(ub[1] - uv0[1], 0.0) << i;
    EXPECT_NEAR(ub[0], uv0[0], 1e-6) << i;  // north keeps u
  }
  // The front: t = +X, b = +Y.
  EXPECT_NEAR(r[0][0], 1.0, 1e-6);
  EXPECT_NEAR(r[1][1], 1.0, 1e-6);
}

TEST_F(TextureSampling, FootprintBoundsTheTrueUvExtentOfThePixel) {
  // Reference: the pixel's ellipse on the surface (w / N.V along the view-tilted axis, w across),
  // mapped to UV by finite differences; its half-length is in [max axis image, sqrt(2) x it].
  const double w = 0.004;
  std::vector<std::pair<std::array<double, 3>, std::array<double, 3>>> nv = {
      {{0, 0, 1}, {0, 0, 1}}};
  for (int i = 0; i < 12; ++i) {
    const auto n = unit(std::sin(i * 0.7) * 0.8, std::cos(i * 1.3) * 0.8, 0.4 + 0.05 * i);
    nv.push_back({n, unit(0.1 * std::sin(i * 1.1), 0.1 * std::cos(i * 0.5), 1.0)});
  }
  std::vector<ProbeQuery> q;
  for (const auto& [n, v] : nv) q.push_back(vec_query(3, n, {v[0], v[1], v[2], w}));
  const auto r = probe(tt, q);
  EXPECT_NEAR(r[0][0], w / M_PI, 1e-7);  // front, straight on: v changes fastest, 1 / pi
  for (std::size_t i = 1; i < nv.size(); ++i) {
    const auto& [n, v] = nv[i];
    const double ndv = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
    std::array<double, 3> a = {v[0] - n[0] * ndv, v[1] - n[1] * ndv, v[2] - n[2] * ndv};
    a = unit(a[0], a[1], a[2]);
    const std::array<double, 3> c = {n[1] * a[2] - n[2] * a[1], n[2] * a[0] - n[0] * a[2],
                                     n[0] * a[1] - n[1] * a[0]};
    const auto uv0 = cpu_uv(n[0], n[1], n[2]);
    double extent = 0;
    for (int k = 0; k < 360; ++k) {
      const double phi = k * M_PI / 180, h = 1e-4;
      const double sa = std::cos(phi) / ndv, sc = std::sin(phi);
      const auto p = unit(n[0] + h * (sa * a[0] + sc * c[0]), n[1] + h * (sa * a[1] + sc * c[1]),
                          n[2] + h * (sa * a[2] + sc * c[2]));
      const auto uv = cpu_uv(p[0], p[1], p[2]);
      extent = std::max(extent, std::hypot(uv[0] - uv0[0], uv[1] - uv0[1]) / h);
    }
    extent *= w;
    EXPECT_LE(r[2 * i][0], extent * 1.001) << i;
    EXPECT_GE(r[2 * i][0], extent / std::sqrt(2.0) * 0.999) << i;
  }
  // Poles, grazing views and garbage stay finite and non-negative.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto g =
      probe(tt, {vec_query(3, {0, 1, 0}, {0, 0, 1, w}), vec_query(3, {0, 0, 1}, {1, 0, 0, w}),
                 vec_query(3, {0, 0, 1}, {0, 0, 1, nan})});
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::isfinite(g[2 * i][0])) << i;
    EXPECT_GE(g[2 * i][0], 0.0f) << i;
  }
}

TEST_F(TextureSampling, PerturbNormalFollowsGltfsConvention) {
  const auto front = std::array<double, 3>{0, 0, 1};
  const auto r =
      probe(tt, {
                    vec_query(4, front, {0.5, 0.5, 1.0, 1.0}),      // flat -> n
                    vec_query(4, front, {1.0, 0.5, 0.5, 1.0}),      // +X -> east (+X at the front)
                    vec_query(4, front, {0.5, 1.0, 0.5, 1.0}),      // +Y (green up) -> north (+Y)
                    vec_query(4, front, {1.0, 1.0, 0.5, 0.0}),      // scale 0 -> n
                    vec_query(4, front, {0.5, 0.5, 0.5, 1.0}),      // zero vector -> n, no NaN
                    vec_query(4, {0, 1, 0}, {0.9, 0.2, 0.7, 2.0}),  // at the pole: unit, finite
                });
  const auto near3 = [](const std::array<float, 4>& a, double x, double y, double z) {
    EXPECT_NEAR(a[0], x, 1e-5);
    EXPECT_NEAR(a[1], y, 1e-5);
    EXPECT_NEAR(a[2], z, 1e-5);
  };
  near3(r[0], 0, 0, 1);
  near3(r[2], 1, 0, 0);
  near3(r[4], 0, 1, 0);
  near3(r[6], 0, 0, 1);
  near3(r[8], 0, 0, 1);
  EXPECT_NEAR(std::hypot(r[10][0], r[10][1], r[10][2]), 1.0, 1e-5);
  // scale 0.5 on (1, 0.5, 1) -> tn = normalize(0.5, 0, 1)
  const auto s = probe(tt, {vec_query(4, front, {1.0, 0.5, 1.0, 0.5})});
  near3(s[0], 0.5 / std::sqrt(1.25), 0, 1 / std::sqrt(1.25));
}

TEST_F(TextureSampling, SampleNormalSlotReturnsTheNormalWhenUnbound) {
  ProbeQuery p;
  p.a = {0.3f, 0.4f, 0.0f, 0};
  p.b = {0.6f, 0.0f, 0.8f, 0};
  p.c = {5, 0, int(TextureSlot::Normal), 0};  // job 0 has no normal texture
  const auto r = probe(tt, {p});
  EXPECT_NEAR(r[0][0], 0.6, 1e-6);
  EXPECT_NEAR(r[0][1], 0.0, 1e-6);
  EXPECT_NEAR(r[0][2], 0.8, 1e-6);
}

}  // namespace
}  // namespace swatchd::compute
