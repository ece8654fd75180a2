// Swatch request options: the same names and rules for the HTTP query string, the CLI flags and
// the tests. Parsing never throws; every rule broken is an ApiError naming the field, the value
// and the rule. Names, words, ranges and defaults come from api/option_table.hpp.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "api/option_table.hpp"
#include "api/quality.hpp"

namespace swatchd::api {

// In the order of their words in api/option_table.hpp (option_words::kTonemap, ...).
enum class Tonemap { PbrNeutral, Aces, None };
// Auto is resolved from the request's Accept header (server/output_format.hpp) before rendering.
enum class Format { Png, Exr, Webp, Jpeg, Avif, Auto };
enum class Layout { Sheet, Json };
enum class Model { Physical, Gltf };

struct Background {
  // Pattern: a high-contrast coloured test card behind the sphere (judging refraction: which way
  // is up, how far lines bend). Checker and Pattern are the plane z = -3 (see scene.glsl).
  enum class Kind { Checker, Environment, Transparent, Color, Pattern };
  Kind kind = Kind::Checker;           // the table's default (option_table_test checks)
  std::array<float, 3> srgb{0, 0, 0};  // Color: the display colour, 0..1 sRGB-encoded
};

struct IorChoice {
  bool from_material = true;  // "material": the material's own KHR_materials_ior (or 1.5)
  double value = 0;           // otherwise the value; 0 is the infinite-IOR mode
};

struct MaterialSelector {
  std::optional<int> index;  // a number selects by index
  std::string name;          // otherwise by exact name
};

// Defaults: the table's.
struct SwatchOptions {
  std::vector<IorChoice> iors{IorChoice{}};  // "material"
  std::vector<MaterialSelector> materials;   // empty = all, in glTF order
  int size = default_integer("size");
  std::string environment{option("environment").default_value};
  double environment_rotation = 0;  // degrees about +Y, finite, -360..360
  Background background;
  Tonemap tonemap = default_choice<Tonemap>("tonemap");
  Format format = default_choice<Format>("format");
  int png_compression = default_integer("png_compression");  // libdeflate level
  int webp_quality = 0;  // 1..100 = lossy WebP at that quality; 0 = lossless
  int jpeg_quality = default_integer("jpeg_quality");  // 1..100
  int avif_quality = default_integer("avif_quality");  // 1..100
  Layout layout = default_choice<Layout>("layout");
  Model model = default_choice<Model>("model");
  bool strict = option("strict").default_value == "true";
  int timeout_ms = 0;  // the request's deadline, queue + render; 0 = the server's maximum
  Quality quality;     // quality= preset, then any explicit knob (samples=, aa=, ...)
};

using Params = std::vector<std::pair<std::string, std::string>>;

// Every query parameter (CLI flag) name parse_options accepts: the names of kOptionTable.
const std::vector<std::string>& option_names();

// Parses and validates. Unknown parameter names are an error (a typo must not be ignored).
Expected<SwatchOptions> parse_options(const Params& params, const Limits& limits);

const char* to_string(Tonemap);
const char* to_string(Format);
const char* to_string(Layout);
const char* to_string(Model);
std::string to_string(const Background&);

}  // namespace swatchd::api
