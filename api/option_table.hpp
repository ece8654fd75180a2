// The one table of request options and service limits. Each option (a query parameter of
// POST /v1/swatches, the same name as a flag of `swatchd render`) and each limit (a flag of both
// commands and a SWATCHD_* variable) is declared here once, with its values or range, its
// default and its help. api::parse_options checks against it; /v1/info, the CLI's --help, the
// README's tables (`swatchd doc-tables`) and the OpenAPI test are generated from it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "api/limits.hpp"

namespace swatchd::api {

enum class OptionKind {
  Choice,   // one word of `choices` (background also takes #rrggbb)
  Integer,  // a decimal integer within `range`
  List,     // a comma list (ior, material); its rules are in `values`
  Name,     // a name of letters, digits, '_' and '-' (environment)
  Number,   // a finite decimal number within `range` (inclusive)
};

// How `swatchd render` takes the option: --name VALUE, --name alone (= "true"), or not at all.
enum class CliForm { Value, Switch, None };

struct IntRange {
  long long min = 0, max = 0;
};

struct OptionSpec {
  std::string_view name;
  OptionKind kind;
  std::span<const std::string_view> choices;  // Choice: the words, in the C++ enum's order
  IntRange range;                             // Integer, Number
  std::string_view default_value;  // "" = none: the quality preset decides, or (material) all
  std::string_view values;         // what the values column says beyond the choices or the range
  std::string_view help;           // one line; for an Integer also the rule its range error names
  CliForm cli = CliForm::Value;
  bool knob = false;  // a quality knob: applied over the `quality` preset, after every option
  std::string_view unset = "";  // what leaving it out means, when there is no default value
};

namespace option_words {
inline constexpr std::string_view kBackground[] = {"checker", "pattern", "environment",
                                                   "transparent"};
inline constexpr std::string_view kTonemap[] = {"pbr-neutral", "aces", "none"};
inline constexpr std::string_view kFormat[] = {"png", "exr", "webp", "jpeg", "avif", "auto"};
inline constexpr std::string_view kLayout[] = {"sheet", "json"};
inline constexpr std::string_view kModel[] = {"physical", "gltf"};
inline constexpr std::string_view kBool[] = {"true", "false"};
inline constexpr std::string_view kQuality[] = {"draft", "preview", "balanced", "final",
                                                "reference"};
inline constexpr std::string_view kIntegrator[] = {"split-sum", "monte-carlo"};
inline constexpr std::string_view kLighting[] = {"full", "draft"};
inline constexpr std::string_view kPrecision[] = {"fp32", "fp64"};
}  // namespace option_words

inline constexpr IntRange kSizeRange{16, 2048};  // pixels per swatch edge

// Every option, in the order the documentation lists them.
inline constexpr OptionSpec kOptionTable[] = {
    {"ior",
     OptionKind::List,
     {},
     {},
     "material",
     "a comma list of `0` (infinite IOR: Fresnel exactly 1), numbers `>= 1` or `material` (the "
     "material's own)",
     "the IORs of the columns, in this order"},
    {"material",
     OptionKind::List,
     {},
     {},
     "",
     "a comma list of indices or names",
     "the materials of the rows, in this order"},
    {"size", OptionKind::Integer, {}, kSizeRange, "256", "", "pixels per swatch edge"},
    {"environment",
     OptionKind::Name,
     {},
     {},
     "studio",
     "`studio`, `white` (uniform 1: the furnace), `sky` (the peers' shared scene), a stem in "
     "`--env-dir`, or `upload` (the multipart part `environment`)",
     "the light"},
    {"environment_rotation",
     OptionKind::Number,
     {},
     {-360, 360},
     "0",
     "",
     "degrees the environment turns about +Y (90 takes a light at +Z to +X; 0 and 360 are the "
     "same)"},
    {"background",
     OptionKind::Choice,
     option_words::kBackground,
     {},
     "checker",
     "`#rrggbb` (`%23rrggbb` in a URL)",
     "behind the sphere (`pattern`: the checker tinted by quadrant, to judge refraction)"},
    {"tonemap",
     OptionKind::Choice,
     option_words::kTonemap,
     {},
     "pbr-neutral",
     "",
     "display transform before the sRGB encoding (every format but `exr`)"},
    {"format",
     OptionKind::Choice,
     option_words::kFormat,
     {},
     "png",
     "",
     "the encoding: `webp` lossless unless `webp_quality`, `jpeg` (opaque backgrounds) at "
     "`jpeg_quality`, `avif` at `avif_quality`, `exr` linear half float (not tone mapped), `auto` "
     "chosen from `Accept`"},
    {"webp_quality",
     OptionKind::Integer,
     {},
     {1, 100},
     "",
     "",
     "lossy WebP at this quality; without it WebP is lossless",
     CliForm::Value,
     false,
     "lossless"},
    {"jpeg_quality",
     OptionKind::Integer,
     {},
     {1, 100},
     "90",
     "",
     "JPEG quality (libjpeg's scale): higher keeps more detail in more bytes"},
    {"avif_quality",
     OptionKind::Integer,
     {},
     {1, 100},
     "90",
     "",
     "AVIF quality (libheif's scale): higher keeps more detail in more bytes"},
    {"png_compression",
     OptionKind::Integer,
     {},
     {0, 12},
     "1",
     "",
     "PNG deflate effort: 0 stores, 1 is fastest, 12 smallest (docs/performance.md)"},
    {"layout",
     OptionKind::Choice,
     option_words::kLayout,
     {},
     "sheet",
     "",
     "one image, rows = materials and columns = IORs (`sheet`), or a manifest with base64 images",
     CliForm::None},
    {"model",
     OptionKind::Choice,
     option_words::kModel,
     {},
     "physical",
     "",
     "the layering: energy-conserving (`physical`) or glTF Appendix B as written"},
    {"strict",
     OptionKind::Choice,
     option_words::kBool,
     {},
     "false",
     "",
     "`true` turns every warning into a 422",
     CliForm::Switch},
    {"timeout_ms",
     OptionKind::Integer,
     {},
     {1, 3600000},
     "",
     "",
     "milliseconds the request may queue and render (at most --render-deadline-ms), then 503 "
     "`deadline_exceeded`",
     CliForm::None,
     false,
     "the server's maximum"},
    {"quality",
     OptionKind::Choice,
     option_words::kQuality,
     {},
     "preview",
     "",
     "preset of the speed/accuracy ladder, fastest first; the options below override it"},
    {"integrator",
     OptionKind::Choice,
     option_words::kIntegrator,
     {},
     "",
     "",
     "the lighting integral",
     CliForm::Value,
     true},
    {"samples",
     OptionKind::Integer,
     {},
     {1, 16384},
     "",
     "",
     "Monte Carlo samples per pixel",
     CliForm::Value,
     true},
    {"aa",
     OptionKind::Integer,
     {},
     {1, 8},
     "",
     "",
     "1 = analytic silhouette coverage, n = n x n samples",
     CliForm::Value,
     true},
    {"env_width",
     OptionKind::Integer,
     {},
     {16, 4096},
     "",
     "",
     "environment width in texels",
     CliForm::Value,
     true},
    {"prefilter_samples",
     OptionKind::Integer,
     {},
     {1, 4096},
     "",
     "",
     "GGX samples per prefiltered texel",
     CliForm::Value,
     true},
    {"specular_levels",
     OptionKind::Integer,
     {},
     {2, 8},
     "",
     "",
     "prefiltered roughness levels",
     CliForm::Value,
     true},
    {"precision",
     OptionKind::Choice,
     option_words::kPrecision,
     {},
     "",
     "",
     "Monte Carlo arithmetic (fp64 needs shaderFloat64)",
     CliForm::Value,
     true},
    {"seed",
     OptionKind::Integer,
     {},
     {0, 2147483647},
     "1",
     "",
     "sampling seed",
     CliForm::Value,
     true},
    {"lighting",
     OptionKind::Choice,
     option_words::kLighting,
     {},
     "",
     "",
     "split sum: two prefiltered levels and irradiance (`full`) or the nearest level and "
     "spherical harmonics (`draft`)",
     CliForm::Value,
     true},
    {"bounces",
     OptionKind::Integer,
     {},
     {1, 256},
     "",
     "",
     "interior chords traced through a transmissive ball",
     CliForm::Value,
     true},
    {"transmission_samples",
     OptionKind::Integer,
     {},
     {1, 64},
     "",
     "",
     "split sum: paths per point through a rough transmissive ball",
     CliForm::Value,
     true},
};

// The row of `name`, or nullptr.
constexpr const OptionSpec* find_option(std::string_view name) {
  for (const OptionSpec& o : kOptionTable) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

// The row of `name`, which must exist (a compile-time error when used in a constant expression).
constexpr const OptionSpec& option(std::string_view name) {
  const OptionSpec* o = find_option(name);
  if (o == nullptr) throw "no such option";  // not reached for the names used in the code
  return *o;
}

// The index of `word` among a Choice's words, or -1.
constexpr int choice_index(const OptionSpec& o, std::string_view word) {
  for (std::size_t i = 0; i < o.choices.size(); ++i) {
    if (o.choices[i] == word) return static_cast<int>(i);
  }
  return -1;
}

// The default of a Choice as its C++ enum (the words are in the enum's order).
template <class E>
constexpr E default_choice(std::string_view name) {
  return static_cast<E>(choice_index(option(name), option(name).default_value));
}

// The default of an Integer.
constexpr int default_integer(std::string_view name) {
  int v = 0;
  for (char c : option(name).default_value) v = v * 10 + (c - '0');
  return v;
}

// "a, b, c": the words of a Choice, as error messages list them.
std::string choice_list(const OptionSpec& o);

// ---- limits -------------------------------------------------------------------------------------

struct LimitSpec {
  std::string_view flag;  // --<flag> on both commands
  std::string_view env;   // and this variable
  std::string_view key;   // the Limits field, and its key in /v1/info's "limits"
  std::string_view help;
  std::uint64_t (*get)(const Limits&);
  void (*set)(Limits&, std::uint64_t);
};

#define SWATCHD_LIMIT_ROW(flag, env, field, help)                                                 \
  LimitSpec {                                                                                     \
    flag, env, #field, help, [](const Limits& l) { return static_cast<std::uint64_t>(l.field); }, \
        [](Limits& l, std::uint64_t v) { l.field = static_cast<decltype(l.field)>(v); }           \
  }

// Every limit; the defaults are Limits' own (api/limits.hpp).
inline constexpr LimitSpec kLimitTable[] = {
    SWATCHD_LIMIT_ROW("max-body-bytes", "SWATCHD_MAX_BODY_BYTES", max_body_bytes,
                      "request body size"),
    SWATCHD_LIMIT_ROW("max-json-depth", "SWATCHD_MAX_JSON_DEPTH", max_json_depth,
                      "glTF JSON nesting depth"),
    SWATCHD_LIMIT_ROW("max-image-pixels", "SWATCHD_MAX_IMAGE_PIXELS", max_image_pixels,
                      "pixels of one decoded texture"),
    SWATCHD_LIMIT_ROW("max-total-pixels", "SWATCHD_MAX_TOTAL_PIXELS", max_total_pixels,
                      "decoded texture pixels per request"),
    SWATCHD_LIMIT_ROW("max-materials", "SWATCHD_MAX_MATERIALS", max_materials,
                      "materials in one upload"),
    SWATCHD_LIMIT_ROW("max-ior-values", "SWATCHD_MAX_IOR_VALUES", max_ior_values,
                      "entries of ior="),
    SWATCHD_LIMIT_ROW("max-swatches", "SWATCHD_MAX_SWATCHES", max_swatches,
                      "materials x IORs per request"),
    SWATCHD_LIMIT_ROW("max-output-pixels", "SWATCHD_MAX_OUTPUT_PIXELS", max_output_pixels,
                      "swatches x size^2 per request"),
    SWATCHD_LIMIT_ROW("max-parts", "SWATCHD_MAX_PARTS", max_multipart_parts,
                      "parts of a multipart upload"),
    SWATCHD_LIMIT_ROW("max-environment-bytes", "SWATCHD_MAX_ENVIRONMENT_BYTES",
                      max_environment_bytes, "an uploaded .hdr/.exr"),
    SWATCHD_LIMIT_ROW("max-environment-side", "SWATCHD_MAX_ENVIRONMENT_SIDE", max_environment_side,
                      "environment width/height"),
    SWATCHD_LIMIT_ROW("result-cache-bytes", "SWATCHD_RESULT_CACHE_BYTES", result_cache_bytes,
                      "rendered answers kept in memory, by content (0 = none)"),
    SWATCHD_LIMIT_ROW("result-cache-disk-bytes", "SWATCHD_RESULT_CACHE_DISK_BYTES",
                      result_cache_disk_bytes, "rendered answers kept in `--result-cache-dir`"),
};
#undef SWATCHD_LIMIT_ROW

}  // namespace swatchd::api
