// The speed/accuracy ladder: named presets, each a point (time per swatch, error against the
// converged reference) measured by tests/bench/bench_quality. Explicit knobs override a preset.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/error.hpp"
#include "api/option_table.hpp"

namespace swatchd::api {

// In the order of their words in api/option_table.hpp (option_words::kIntegrator, ...).
enum class Integrator { SplitSum, MonteCarlo };
enum class Precision { Fp32, Fp64 };
// Split sum only: `full` = two prefiltered levels blended by roughness + irradiance map;
// `draft` = the nearest level + 9-coefficient spherical-harmonic irradiance (no trigonometry).
enum class Lighting { Full, Draft };

struct Quality {
  std::string preset{option("quality").default_value};
  Integrator integrator = Integrator::SplitSum;
  Lighting lighting = Lighting::Full;
  // Monte Carlo samples per pixel (the cap when target_error > 0). Split sum ignores it.
  int samples = 1;
  // Split sum: 1 = analytic silhouette coverage, n >= 2 = n x n samples in silhouette pixels.
  // Monte Carlo always jitters each sample over the pixel (a box filter).
  int aa = 1;
  int env_width = 1024;          // environment level-0 width (downsampled to it)
  int prefilter_samples = 1024;  // GGX samples per prefiltered texel (docs/quality.md)
  int specular_levels = 6;       // prefiltered roughness levels
  int irradiance_width = 64;     // irradiance level width (the diffuse lighting, both integrators)
  Precision precision = Precision::Fp32;  // Monte Carlo arithmetic and accumulation
  // Transmission: interior chords followed per path (a smooth ball leaves out at most
  // 1 / (e (bounces + 1)) of what entered; a rough one more: transmission_test.cpp), and, split sum
  // only, paths per shading point through a rough transmissive ball (a power of two <= 64; Monte
  // Carlo takes one per sample).
  int bounces = 32;
  int transmission_samples = 16;
  // Monte Carlo, progressive: stop once the per-pixel standard error of the mean (linear
  // luminance, relative to max(value, 0.05)), root mean square over the image, is below this
  // (or `samples` is reached); 0 = exactly `samples`.
  double target_error = 0;
  // Monte Carlo: environment samples per path (MIS with the path's one BSDF sample, counted in
  // the weights; swatch_mc.comp). 1 on `reference`, the yardstick the others are checked by.
  int light_samples = 1;
  // Monte Carlo: > 0 = filtered importance sampling (Krivanek & Colbert 2008; swatch_mc.comp) of
  // the variants it covers (opaque, no clear coat, no anisotropy), deterministic: this many GGX
  // samples per camera ray, read from the box-filtered pyramid of the environment, and
  // `filtered_rays` camera rays per pixel. The other variants keep Monte Carlo. 0 on `reference`.
  int filtered_samples = 0;
  int filtered_rays = 1;
  // Monte Carlo: > 0 = the texel quadrature (swatch_mc.comp, shade_quadrature) of the variants it
  // covers (filtered importance sampling's, and no iridescence), deterministic: the lobe summed
  // over the map's texels, each refined until its estimated midpoint error is below this share
  // of the lobe; one camera ray per pixel, up to `quadrature_rays` (a square) toward the
  // silhouette. It takes precedence over filtered_samples. 0 on `reference`.
  double quadrature_tolerance = 0;
  // The quadrature takes the materials at least this rough (roughnessFactor); the smoother ones
  // keep Monte Carlo. 0: every material it covers.
  double quadrature_min_roughness = 0;
  int quadrature_rays = 16;
  // Monte Carlo sequences are seeded: deterministic output. No preset changes it.
  unsigned seed = static_cast<unsigned>(default_integer("seed"));
};

// draft < preview (default) < final < reference, fastest first: the words of the table's
// quality row, in its order.
const std::vector<Quality>& quality_presets();
Expected<Quality> quality_preset(const std::string& name);
nlohmann::json quality_json(const Quality& q);

}  // namespace swatchd::api
