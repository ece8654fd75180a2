// Environments: the built-in procedural ones, and prefiltering any equirectangular map into
// what the split-sum shading reads (specular levels by roughness, plus irradiance).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "compute/renderer.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

// "studio" (default: soft key, fill, rim, floor bounce), "white" (uniform radiance 1: the
// furnace), "sky" (the shared scene of shared/research/peers.md, for side-by-side runs).
const std::vector<std::string>& builtin_environment_names();
// The built-in map of that name, or nullptr.
std::shared_ptr<const EnvironmentImage> make_builtin_environment(const std::string& name);

struct PrefilterSettings {
  int max_base_width = 1024;  // level 0 (roughness 0) is the source, downsampled to this
  int specular_levels = 6;    // roughness i / (levels - 1)
  int samples = 1024;         // GGX samples per texel per level
  int irradiance_width = 64;  // irradiance level width; brute force over a source mip as wide
  std::string key() const;
};

// A 2x2 solid-angle-weighted mip chain of vec4 texels; levels[i] = (first texel, w, h, 0).
struct MipChain {
  std::vector<float> texels;
  std::vector<std::array<int, 4>> levels;
};
MipChain build_mip_chain(const EnvironmentImage& image, int max_base_width);

// Specular levels rougher than this are prefiltered by summing the GGX lobe at V = N, weight
// D(h) G1(L), over every texel of a small mip (prefilter.comp mode 2); the smoother ones by
// importance sampling (mode 0, weight N.L; prefilter_sample_table).
constexpr float kExactPrefilterRoughness = 0.5f;

// One specular level's GGX samples as prefilter.comp reads them after the source's 16 level
// records (texels of 4 floats): (source level count, groups, 1 / summed weight, 0), one texel
// per group of samples that read the same source level (level, first texel, end, 0), then per
// sample the reflected direction in the texel's tangent frame (z = N.L, its weight) and 0.
// `samples` Hammersley points at V = N, those below the horizon dropped; each reads the level
// whose texels are as large as its solid angle, or the next (dithered by its fraction).
std::vector<float> prefilter_sample_table(const MipChain& chain, float roughness, int samples);

struct PrefilteredEnvironment {
  std::unique_ptr<Buffer> texels;  // every level, vec4 each
  std::unique_ptr<Buffer> layout;  // GpuEnvLayout
  std::unique_ptr<Buffer> cdf;     // luminance CDFs of level 0 (Monte Carlo light sampling)
};

// Piecewise-constant importance sampling of an equirect level: a marginal CDF over rows (h + 1
// floats) followed by one conditional CDF per row (w + 1 floats each). Texel weight is
// (the largest luminance of its 3 x 3 neighbourhood + 1% of the mean) x sin(theta): every
// direction keeps a non-zero density, and bilinear lookups never outshine their density.
std::vector<float> build_environment_cdf(const float* rgba, int width, int height);

api::Expected<PrefilteredEnvironment> prefilter_environment(Device& device,
                                                            const EnvironmentImage& image,
                                                            const PrefilterSettings& settings);

}  // namespace swatchd::compute
