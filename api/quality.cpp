#include "api/quality.hpp"

namespace swatchd::api {

namespace {
constexpr const char* kDeprecatedAlias =
    "quality=draft is deprecated: an alias of preview (same parameters, same images); use "
    "quality=preview";
bool is_deprecated_alias(const std::string& preset) {
  return preset == "draft" || preset.rfind("draft+", 0) == 0;
}
}  // namespace

const std::vector<Quality>& quality_presets() {
  static const std::vector<Quality> presets = [] {
    Quality preview;  // the defaults of Quality

    // Deprecated: an alias of preview. Its own settings (a 256-wide map, the nearest level,
    // spherical-harmonic irradiance) rendered in 14.6 ms per 256 x 256 swatch against preview's
    // 18.9 (docs/quality.md): the kernel's cost is the material and the two lookups, not the
    // lighting, so no split sum comes near the ladder's 1 ms for it, and it was less accurate
    // than preview. The name stays so that requests keep working; kDeprecatedAlias says so.
    Quality draft = preview;
    draft.preset = "draft";

    Quality balanced;  // Monte Carlo at a few samples per pixel
    balanced.preset = "balanced";
    balanced.integrator = Integrator::MonteCarlo;
    balanced.samples = 64;
    balanced.bounces = 32;
    // Four environment samples per path: under the warehouse map (64 x 64, physical) the worst
    // panel error fell from 11.45 to 6.54/255 for 1.5x the CPU time (docs/quality.md).
    balanced.light_samples = 4;
    // Opaque variants by the texel quadrature instead (glass keeps the 64 samples above): worst
    // panel error 1.28 / 2.76 / 1.98 against Monte Carlo's 2.13 / 6.54 / 2.58 under studio, the
    // warehouse and qwantani, in 1.3 s a swatch against 1.6 (docs/quality.md, "The texel
    // quadrature"). 16 rays: 0.71 / 2.70 / 1.44 in 2.3 s.
    balanced.quadrature_tolerance = 0.03;
    balanced.quadrature_rays = 4;

    Quality final_q;
    final_q.preset = "final";
    final_q.integrator = Integrator::MonteCarlo;
    final_q.samples = 1024;
    final_q.bounces = 64;
    // Each swatch stops once its RMS relative standard error is below 0.4 % (checked from 8
    // batches of 64 on), 1024 samples at most.
    final_q.target_error = 0.004;
    // Materials at least 0.2 rough by the texel quadrature, tighter and with more rays than
    // balanced's: more accurate than 1024 samples there (gold r0.3 under the warehouse 2.53 ->
    // 1.6), less on the smoother ones, which keep Monte Carlo (docs/quality.md).
    final_q.quadrature_tolerance = 0.01;
    final_q.quadrature_rays = 16;
    final_q.quadrature_min_roughness = 0.2;

    Quality reference;
    reference.preset = "reference";
    reference.integrator = Integrator::MonteCarlo;
    reference.samples = 4096;
    reference.precision = Precision::Fp64;
    reference.target_error = 0.003;
    reference.irradiance_width = 128;
    reference.bounces = 128;
    return std::vector<Quality>{draft, preview, balanced, final_q, reference};
  }();
  return presets;
}

Expected<Quality> quality_preset(const std::string& name) {
  std::string names;
  for (const auto& q : quality_presets()) {
    if (q.preset == name) return q;
    names += (names.empty() ? "" : ", ") + q.preset;
  }
  return make_error(ErrorCode::InvalidOption,
                    "quality: '" + name.substr(0, 40) + "' is not a preset; presets: " + names,
                    "quality");
}

nlohmann::json quality_json(const Quality& q) {
  nlohmann::json j = {
      {"name", q.preset},
      {"integrator", std::string(option_words::kIntegrator[static_cast<int>(q.integrator)])},
      {"lighting", std::string(option_words::kLighting[static_cast<int>(q.lighting)])},
      {"samples", q.samples},
      {"aa", q.aa},
      {"env_width", q.env_width},
      {"prefilter_samples", q.prefilter_samples},
      {"specular_levels", q.specular_levels},
      {"irradiance_width", q.irradiance_width},
      {"precision", std::string(option_words::kPrecision[static_cast<int>(q.precision)])},
      {"target_error", q.target_error},
      {"light_samples", q.light_samples},
      {"filtered_samples", q.filtered_samples},
      {"filtered_rays", q.filtered_rays},
      {"quadrature_tolerance", q.quadrature_tolerance},
      {"quadrature_rays", q.quadrature_rays},
      {"quadrature_min_roughness", q.quadrature_min_roughness},
      {"bounces", q.bounces},
      {"transmission_samples", q.transmission_samples},
      {"seed", q.seed}};
  if (is_deprecated_alias(q.preset)) j["deprecated"] = kDeprecatedAlias;
  return j;
}

}  // namespace swatchd::api
