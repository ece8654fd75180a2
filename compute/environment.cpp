#include "compute/environment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <glm/glm.hpp>

#include "compute/gpu_types.hpp"
#include "compute/texel_moments.hpp"

namespace swatchd::compute {
namespace {

constexpr double kPi = 3.14159265358979323846;
// prefilter.comp's source_layout: 16 level records and the info texel before the sample groups.
constexpr int kPrefilterLayoutTexels = 17;

// Same mapping as compute/shaders/equirect.glsl, from the sines and cosines of
// phi = (u - 0.5) 2 pi and theta = v pi.
glm::vec3 texel_direction(double sin_phi, double cos_phi, double sin_theta, double cos_theta) {
  return glm::vec3(float(sin_theta * sin_phi), float(cos_theta), float(-sin_theta * cos_phi));
}

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// A round soft box of angular radius `radius` (radians) around `axis`, soft over its outer 30%.
struct SoftBox {
  SoftBox(glm::vec3 axis_, float radius_, glm::vec3 radiance_)
      : axis(glm::normalize(axis_)),
        radius(radius_),
        radiance(radiance_),
        outside_cos(std::cos(radius_) - 1e-3f) {}
  glm::vec3 axis;
  float radius;
  glm::vec3 radiance;
  // Below this cosine the angle is past the radius by far more than acos's error: the box adds
  // exactly 0 there (1 - smoothstep = 0), so the acos is skipped.
  float outside_cos;

  glm::vec3 operator()(glm::vec3 d) const {
    const float c = glm::dot(d, axis);
    if (c < outside_cos) return glm::vec3(0.0f);
    const float angle = std::acos(std::clamp(c, -1.0f, 1.0f));
    return radiance * (1.0f - smoothstep(0.7f * radius, radius, angle));
  }
};

glm::vec3 studio(glm::vec3 d) {
  const glm::vec3 ceiling(0.34f, 0.34f, 0.36f), wall(0.20f, 0.20f, 0.20f),
      floor_bounce(0.16f, 0.14f, 0.12f);
  glm::vec3 c = d.y >= 0 ? glm::mix(wall, ceiling, smoothstep(0.0f, 1.0f, d.y))
                         : glm::mix(wall, floor_bounce, smoothstep(0.0f, 0.25f, -d.y));
  static const SoftBox key({-0.6f, 0.7f, 0.6f}, 0.28f, {9.0f, 8.6f, 8.0f});    // upper left, front
  static const SoftBox fill({0.85f, 0.2f, 0.5f}, 0.40f, {1.3f, 1.4f, 1.5f});   // right
  static const SoftBox rim({0.25f, 0.55f, -0.8f}, 0.16f, {5.0f, 5.0f, 5.0f});  // behind
  c += key(d);
  c += fill(d);
  c += rim(d);
  return c;
}

// shared/research/peers.md: the environment every peer rendered, for side-by-side runs.
glm::vec3 sky(glm::vec3 d) {
  const glm::vec3 ground(0.22f, 0.19f, 0.16f), horizon(0.60f), zenith(0.15f, 0.27f, 0.55f);
  const glm::vec3 key = glm::normalize(glm::vec3(-1, 1, 1));
  const glm::vec3 c = glm::mix(glm::mix(ground, horizon, smoothstep(-0.25f, 0.0f, d.y)), zenith,
                               std::max(d.y, 0.0f));
  return c + glm::vec3(10.0f * std::exp(50.0f * (glm::dot(d, key) - 1.0f)));
}

template <class F>
std::shared_ptr<EnvironmentImage> bake(const std::string& name, int width, F radiance) {
  auto img = std::make_shared<EnvironmentImage>();
  img->width = width;
  img->height = width / 2;
  img->key = "builtin:" + name;
  img->rgb.resize(std::size_t(img->width) * img->height * 3);
  const int ss = 2;  // 2x2 samples per texel, so soft-box edges are not aliased in the source
  // The sines and cosines of every sample column's phi and row's theta, computed once.
  std::vector<double> sin_phi(std::size_t(img->width) * ss), cos_phi(sin_phi.size());
  for (int x = 0; x < img->width; ++x)
    for (int i = 0; i < ss; ++i) {
      const double phi = ((x + (i + 0.5) / ss) / img->width - 0.5) * 2.0 * kPi;
      sin_phi[std::size_t(x) * ss + i] = std::sin(phi);
      cos_phi[std::size_t(x) * ss + i] = std::cos(phi);
    }
  std::vector<double> sin_theta(std::size_t(img->height) * ss), cos_theta(sin_theta.size());
  for (int y = 0; y < img->height; ++y)
    for (int j = 0; j < ss; ++j) {
      const double theta = (y + (j + 0.5) / ss) / img->height * kPi;
      sin_theta[std::size_t(y) * ss + j] = std::sin(theta);
      cos_theta[std::size_t(y) * ss + j] = std::cos(theta);
    }
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      glm::vec3 sum(0);
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const std::size_t col = std::size_t(x) * ss + i, row = std::size_t(y) * ss + j;
          sum +=
              radiance(texel_direction(sin_phi[col], cos_phi[col], sin_theta[row], cos_theta[row]));
        }
      sum /= float(ss * ss);
      float* p = &img->rgb[(std::size_t(y) * img->width + x) * 3];
      p[0] = sum.x, p[1] = sum.y, p[2] = sum.z;
    }
  return img;
}

// The first level of the chain no wider than `width` texels (the last if none is).
int first_level_no_wider(const MipChain& chain, int width) {
  int i = 0;
  while (i + 1 < int(chain.levels.size()) && chain.levels[i][1] > width) ++i;
  return i;
}

}  // namespace

const std::vector<std::string>& builtin_environment_names() {
  static const std::vector<std::string> names = {"studio", "white", "sky"};
  return names;
}

std::shared_ptr<const EnvironmentImage> make_builtin_environment(const std::string& name) {
  if (name == "studio") return bake(name, 1024, studio);
  if (name == "sky") return bake(name, 1024, sky);
  if (name == "white") return bake(name, 16, [](glm::vec3) { return glm::vec3(1.0f); });
  return nullptr;
}

std::string PrefilterSettings::key() const {
  return "w" + std::to_string(max_base_width) + ",l" + std::to_string(specular_levels) + ",s" +
         std::to_string(samples) + ",i" + std::to_string(irradiance_width);
}

MipChain build_mip_chain(const EnvironmentImage& image, int max_base_width) {
  MipChain chain;
  // Level 0: the image, halved (solid-angle weighted) until it fits max_base_width.
  int w = image.width, h = image.height;
  std::vector<float> cur(std::size_t(w) * h * 4);
  for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = image.rgb[i * 3 + c];
      // Non-finite or negative radiance in a user map becomes 0: it would poison every level.
      cur[i * 4 + c] = (v > 0 && std::isfinite(v)) ? v : 0.0f;
    }
    cur[i * 4 + 3] = 1.0f;
  }
  auto halve = [&](const std::vector<float>& src, int sw, int sh, int& dw, int& dh) {
    dw = std::max(1, sw / 2);
    dh = std::max(1, sh / 2);
    std::vector<float> dst(std::size_t(dw) * dh * 4, 0.0f);
    const int fx = sw / dw, fy = sh / dh;
    for (int y = 0; y < dh; ++y)
      for (int x = 0; x < dw; ++x) {
        double acc[3] = {0, 0, 0}, wsum = 0;
        for (int j = 0; j < fy; ++j) {
          const int sy = y * fy + j;
          const double wrow = row_solid_angle(sy, sw, sh);
          for (int i = 0; i < fx; ++i) {
            const float* p = &src[(std::size_t(sy) * sw + x * fx + i) * 4];
            for (int c = 0; c < 3; ++c) acc[c] += p[c] * wrow;
            wsum += wrow;
          }
        }
        float* q = &dst[(std::size_t(y) * dw + x) * 4];
        for (int c = 0; c < 3; ++c) q[c] = float(acc[c] / wsum);
        q[3] = 1.0f;
      }
    return dst;
  };
  while (w > max_base_width && w >= 2) {
    int nw, nh;
    cur = halve(cur, w, h, nw, nh);
    w = nw, h = nh;
  }
  for (;;) {
    chain.levels.push_back({int(chain.texels.size() / 4), w, h, 0});
    chain.texels.insert(chain.texels.end(), cur.begin(), cur.end());
    if (w <= 8 || h <= 4 || chain.levels.size() == 16) break;
    int nw, nh;
    cur = halve(cur, w, h, nw, nh);
    w = nw, h = nh;
  }
  return chain;
}

std::vector<float> build_environment_cdf(const float* rgba, int w, int h) {
  std::vector<double> lum(std::size_t(w) * h), weight(std::size_t(w) * h);
  double mean = 0;
  for (std::size_t i = 0; i < lum.size(); ++i) {
    lum[i] = 0.2126 * rgba[i * 4] + 0.7152 * rgba[i * 4 + 1] + 0.0722 * rgba[i * 4 + 2];
    mean += lum[i];
  }
  // The lookups are bilinear, so a bright texel lights its neighbours' directions too: weight
  // each texel by the brightest of its 3 x 3 neighbourhood, or samples landing next to a tiny
  // bright source (a dark texel, low density, bright bilinear value) become fireflies.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double m = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = std::clamp(y + dy, 0, h - 1), xx = ((x + dx) % w + w) % w;
          m = std::max(m, lum[std::size_t(yy) * w + xx]);
        }
      weight[std::size_t(y) * w + x] = m;
    }
  mean /= double(weight.size());
  const double eps = mean > 0 ? 0.01 * mean : 1.0;
  std::vector<float> out(std::size_t(h + 1) + std::size_t(h) * (w + 1));
  std::vector<double> row_sum(h);
  for (int y = 0; y < h; ++y) {
    const double sin_theta = std::sin(kPi * (y + 0.5) / h);
    double acc = 0;
    float* cdf = &out[std::size_t(h + 1) + std::size_t(y) * (w + 1)];
    std::vector<double> running(w + 1, 0.0);
    for (int x = 0; x < w; ++x) {
      acc += (weight[std::size_t(y) * w + x] + eps) * sin_theta;
      running[x + 1] = acc;
    }
    for (int x = 0; x <= w; ++x) cdf[x] = float(running[x] / acc);
    cdf[w] = 1.0f;
    row_sum[y] = acc;
  }
  double total = 0;
  for (double r : row_sum) total += r;
  double acc = 0;
  out[0] = 0.0f;
  for (int y = 0; y < h; ++y) {
    acc += row_sum[y];
    out[y + 1] = float(acc / total);
  }
  out[h] = 1.0f;
  return out;
}

std::vector<float> prefilter_sample_table(const MipChain& chain, float roughness, int samples) {
  const int count = int(chain.levels.size());
  const double alpha = double(roughness) * roughness, a2 = alpha * alpha;
  const double texel_solid_angle = 4.0 * kPi / (double(chain.levels[0][1]) * chain.levels[0][2]);
  const int n = std::clamp(samples, 1, 4096);
  struct Sample {
    int level;
    std::array<float, 4> texel;
  };
  std::vector<Sample> kept;
  double weight = 0;
  for (int i = 0; i < n; ++i) {
    // Point i of the Hammersley set (sampling.glsl's hammersley), then a visible normal of GGX at
    // V = N (sample_ggx_vndf with v = +Z): the cap z in (-1, 1], plus +Z, scaled by alpha.
    std::uint32_t bits = std::uint32_t(i);
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    const double u0 = double(i) / n, u1 = double(bits) * 2.3283064365386963e-10;
    const double phi = 2.0 * kPi * u0, z = 1.0 - 2.0 * u1;
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - z * z));
    glm::dvec3 m(alpha * sin_theta * std::cos(phi), alpha * sin_theta * std::sin(phi), z + 1.0);
    const double len = glm::length(m);
    m = len > 0 ? m / len : glm::dvec3(0, 0, 1);
    const glm::dvec3 l = 2.0 * m.z * m - glm::dvec3(0, 0, 1);
    if (l.z <= 0) continue;
    // Its density over directions, D(h) N.H / (4 V.H) = D / 4 with V = N, gives its solid angle
    // and so the source level whose texels are as large (filtered importance sampling, no bias:
    // a bias of +1 blurred the warehouse's windows out of gold r0.3, docs/quality.md).
    const double d = m.z * m.z * (a2 - 1.0) + 1.0;
    const double pdf = a2 / (kPi * d * d) * 0.25;
    const double lod =
        std::clamp(0.5 * std::log2(1.0 / (n * pdf * texel_solid_angle)), 0.0, double(count - 1));
    // One level per sample, not a blend of two: level floor(lod) + 1 when a third coordinate of
    // the set (the base-3 radical inverse of i) is below lod's fraction. Over the lobe this is
    // the trilinear blend in the mean, at half the reads (measured: docs/quality.md).
    int level = int(std::floor(lod));
    double xi = 0;
    for (int k = i, f = 3; k > 0; k /= 3, f *= 3) xi += double(k % 3) / f;
    if (xi < lod - level) level = std::min(level + 1, count - 1);
    kept.push_back({level, {float(l.x), float(l.y), float(l.z), 0.0f}});
    weight += l.z;
  }
  // Grouped by source level (stable: within a group, in the set's order).
  std::stable_sort(kept.begin(), kept.end(),
                   [](const Sample& x, const Sample& y) { return x.level < y.level; });
  std::vector<std::array<float, 4>> groups;
  for (std::size_t i = 0; i < kept.size(); ++i)
    if (i == 0 || kept[i].level != kept[i - 1].level)
      groups.push_back({float(kept[i].level), float(i), float(i + 1), 0.0f});
    else
      groups.back()[2] = float(i + 1);
  const float first = float(kPrefilterLayoutTexels + groups.size());
  for (auto& g : groups) g[1] += first, g[2] += first;
  std::vector<float> out;
  out.reserve(4 * (1 + groups.size() + kept.size()));
  const float info[4] = {float(count), float(groups.size()),
                         weight > 0 ? float(1.0 / weight) : 0.0f, 0.0f};
  out.insert(out.end(), info, info + 4);
  for (const auto& g : groups) out.insert(out.end(), g.begin(), g.end());
  for (const auto& k : kept) out.insert(out.end(), k.texel.begin(), k.texel.end());
  return out;
}

api::Expected<PrefilteredEnvironment> prefilter_environment(Device& device,
                                                            const EnvironmentImage& image,
                                                            const PrefilterSettings& settings) {
  if (image.width < 2 || image.height < 1 ||
      image.rgb.size() != std::size_t(image.width) * image.height * 3)
    return api::make_error(api::ErrorCode::InvalidOption, "environment: the image is empty",
                           "environment");
  const int levels = std::clamp(settings.specular_levels, 2, 8);
  const MipChain chain = build_mip_chain(image, settings.max_base_width);

  // Output layout: level 0 = source level 0; level i >= 1 shrinks with its blur; irradiance 64x32.
  GpuEnvLayout layout{};
  int next = 0;
  std::vector<std::array<int, 4>> targets;
  for (int i = 0; i < levels; ++i) {
    int w = i == 0 ? chain.levels[0][1] : std::max(32, std::min(chain.levels[0][1], 512 >> i));
    int h = i == 0 ? chain.levels[0][2] : std::max(1, w / 2);
    layout.spec[i] = {next, w, h, 0};
    next += w * h;
  }
  // The irradiance source: the first mip no wider than the irradiance level.
  const int irr_width = std::clamp(settings.irradiance_width, 8, 256);
  const int irr_source = first_level_no_wider(chain, irr_width);
  const int iw = std::min(irr_width, chain.levels[0][1]), ih = std::max(1, iw / 2);
  layout.irradiance = {next, iw, ih, 0};
  next += iw * ih;
  // The box-filtered pyramid of level 0 (filtered importance sampling reads it by footprint):
  // mip[0] is level 0 itself, the coarser levels follow the irradiance level.
  const int mips = std::min<int>(int(chain.levels.size()), int(layout.mip.size()));
  // Each level's (centroid, solid angle) texels follow the coarser levels: mip[i].w is their
  // first (level 0's after the irradiance).
  layout.mip[0] = layout.spec[0];
  layout.mip[0][3] = next;
  next += chain.levels[0][1] * chain.levels[0][2];
  for (int i = 1; i < mips; ++i) {
    const int texels = chain.levels[i][1] * chain.levels[i][2];
    layout.mip[i] = {next, chain.levels[i][1], chain.levels[i][2], next + texels};
    next += 2 * texels;
  }
  layout.counts = {levels, mips, 0, 0};
  const int w0 = chain.levels[0][1], h0 = chain.levels[0][2];
  layout.cdf = {0, h0 + 1, w0, h0};

  auto source = device.create_buffer(chain.texels.size() * sizeof(float));
  if (!source) return source.error();
  std::memcpy((*source)->data(), chain.texels.data(), chain.texels.size() * sizeof(float));
  PrefilteredEnvironment out;
  auto texels = device.create_buffer(std::size_t(next) * 16);
  if (!texels) return texels.error();
  out.texels = std::move(*texels);
  auto layout_buffer = device.create_buffer(sizeof layout);
  if (!layout_buffer) return layout_buffer.error();
  out.layout = std::move(*layout_buffer);
  std::memcpy(out.layout->data(), &layout, sizeof layout);
  const std::vector<float> cdf = build_environment_cdf(chain.texels.data(), w0, h0);
  auto cdf_buffer = device.create_buffer(cdf.size() * sizeof(float));
  if (!cdf_buffer) return cdf_buffer.error();
  out.cdf = std::move(*cdf_buffer);
  std::memcpy(out.cdf->data(), cdf.data(), cdf.size() * sizeof(float));
  // Level 0 (roughness 0, a perfect mirror) is the source itself.
  std::memcpy(out.texels->data(), chain.texels.data(),
              std::size_t(chain.levels[0][1]) * chain.levels[0][2] * 16);
  const std::vector<std::vector<float>> centroids = mip_centroids(chain);
  std::memcpy(out.texels->as<float>() + std::size_t(layout.mip[0][3]) * 4, centroids[0].data(),
              centroids[0].size() * sizeof(float));
  for (int i = 1; i < mips; ++i) {
    std::memcpy(out.texels->as<float>() + std::size_t(layout.mip[i][0]) * 4,
                chain.texels.data() + std::size_t(chain.levels[i][0]) * 4,
                std::size_t(chain.levels[i][1]) * chain.levels[i][2] * 16);
    std::memcpy(out.texels->as<float>() + std::size_t(layout.mip[i][3]) * 4, centroids[i].data(),
                centroids[i].size() * sizeof(float));
  }

  struct Push {
    std::array<int, 4> target;
    int source;
    float alpha;
    int pad[2];
  };
  constexpr Workgroup kWorkgroup{8, 8};
  auto kernel = device.kernel("prefilter.comp", {}, {kWorkgroup, sizeof(Push), {}});
  if (!kernel) return kernel.error();
  // prefilter.comp's source_layout texels, one buffer per dispatch: the source's level records,
  // then the level's samples (prefilter_sample_table), or the irradiance's texel moments.
  std::vector<float> level_records(std::size_t(4) * 16, 0.0f);
  for (std::size_t i = 0; i < chain.levels.size(); ++i)
    for (int c = 0; c < 4; ++c) level_records[i * 4 + c] = float(chain.levels[i][c]);
  std::vector<std::unique_ptr<Buffer>> tables;
  std::vector<Dispatch> dispatches;
  auto add = [&](std::array<int, 4> target, const std::vector<float>& samples, int source_level,
                 float alpha) -> api::Status {
    auto table = device.create_buffer((level_records.size() + samples.size()) * sizeof(float));
    if (!table) return table.error();
    std::memcpy((*table)->data(), level_records.data(), level_records.size() * sizeof(float));
    std::memcpy((*table)->as<float>() + level_records.size(), samples.data(),
                samples.size() * sizeof(float));
    Push push{target, source_level, alpha, {0, 0}};
    dispatches.push_back({*kernel,
                          {{Binding::PrefilterSource, source->get()},
                           {Binding::EnvTexels, out.texels.get()},
                           {Binding::PrefilterSourceLayout, table->get()}},
                          push_bytes(push),
                          groups_for(std::uint32_t(target[1]), kWorkgroup.x),
                          groups_for(std::uint32_t(target[2]), kWorkgroup.y),
                          1});
    tables.push_back(std::move(*table));
    return api::ok_status();
  };
  const float info[4] = {float(chain.levels.size()), 0, 0, 0};
  const std::vector<float> no_samples(info, info + 4);
  for (int i = 1; i < levels; ++i) {
    auto t = layout.spec[i];
    const float roughness = float(i) / float(levels - 1);
    // A rough level sums its lobe over every texel of the first mip no wider than the level
    // (prefilter.comp mode 2): the lobe spans tens of that mip's texels, so the sum is exact to
    // the map's resolution, at about 4.7 M lobe terms for the six levels of 1024 x 512.
    // The smoother levels sample theirs (mode 0): a mip fine enough for them would cost 10x
    // more, and their weight (N.L) is the one the view's lobe and the level interpolation
    // were fitted on (docs/quality.md: D G1 there made gold r0.3 worse under every map).
    auto added = roughness > kExactPrefilterRoughness
                     ? add({t[0], t[1], t[2], 2}, no_samples, first_level_no_wider(chain, t[1]),
                           roughness * roughness)
                     : add({t[0], t[1], t[2], 0},
                           prefilter_sample_table(chain, roughness, settings.samples), 0, 0.0f);
    if (!added) return added.error();
  }
  std::vector<float> moments = no_samples;
  const std::vector<float> m = irradiance_moments(chain, irr_source);
  moments.insert(moments.end(), m.begin(), m.end());
  auto added = add({layout.irradiance[0], iw, ih, 1}, moments, irr_source, 0.0f);
  if (!added) return added.error();
  auto status = device.run(dispatches);
  if (!status) return status.error();
  // Project the (smooth, cosine-convolved) irradiance level onto 9 spherical harmonics: the
  // draft rung evaluates them as a polynomial in N, with no texture fetch and no trigonometry.
  {
    auto* layout_out = out.layout->as<GpuEnvLayout>();
    const float* irr = out.texels->as<float>() + std::size_t(layout.irradiance[0]) * 4;
    double sh[9][3] = {};
    // Each basis function is integrated exactly over each texel (the map is constant over a
    // texel), not sampled at its centre times its solid angle: that midpoint rule is off by
    // O(dtheta^2), 2% on the 16 x 8 `white` map, so the furnace came out 0.984..1.022, not 1.
    // d = (sin t sin p, cos t, -sin t cos p), dOmega = sin t dt dp (texel_direction).
    for (int y = 0; y < ih; ++y) {
      const double t0 = kPi * y / ih, t1 = kPi * (y + 1) / ih;
      const double c0 = std::cos(t0), c1 = std::cos(t1), s0 = std::sin(t0), s1 = std::sin(t1);
      const double i_1 = c0 - c1;                              // Int sin t dt
      const double i_c = 0.5 * (s1 * s1 - s0 * s0);            // Int cos t sin t dt
      const double i_cc = (c0 * c0 * c0 - c1 * c1 * c1) / 3;   // Int cos^2 t sin t dt
      const double i_sss = i_1 - i_cc;                         // Int sin^3 t dt
      const double i_ssc = (s1 * s1 * s1 - s0 * s0 * s0) / 3;  // Int sin^2 t cos t dt
      const double i_ss = 0.5 * (t1 - t0) - 0.25 * (std::sin(2 * t1) - std::sin(2 * t0));  // sin^2
      for (int x = 0; x < iw; ++x) {
        const double p0 = (double(x) / iw - 0.5) * 2 * kPi,
                     p1 = (double(x + 1) / iw - 0.5) * 2 * kPi;
        const double dp = p1 - p0;
        const double j_s = std::cos(p0) - std::cos(p1), j_c = std::sin(p1) - std::sin(p0);
        const double j_ss = 0.5 * dp - 0.25 * (std::sin(2 * p1) - std::sin(2 * p0));
        const double j_cc = dp - j_ss;
        const double j_sc = 0.5 * (std::sin(p1) * std::sin(p1) - std::sin(p0) * std::sin(p0));
        const double b[9] = {0.282095 * i_1 * dp,
                             0.488603 * i_c * dp,
                             -0.488603 * i_ss * j_c,
                             0.488603 * i_ss * j_s,
                             1.092548 * i_ssc * j_s,
                             -1.092548 * i_ssc * j_c,
                             0.315392 * (3 * i_sss * j_cc - i_1 * dp),
                             -1.092548 * i_sss * j_sc,
                             0.546274 * (i_sss * j_ss - i_cc * dp)};
        const float* p = irr + (std::size_t(y) * iw + x) * 4;
        for (int k = 0; k < 9; ++k)
          for (int c = 0; c < 3; ++c) sh[k][c] += p[c] * b[k];
      }
    }
    for (int k = 0; k < 9; ++k)
      layout_out->sh[k] = {float(sh[k][0]), float(sh[k][1]), float(sh[k][2]), 0.0f};
  }
  return out;
}

}  // namespace swatchd::compute
