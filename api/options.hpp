// Swatch request options: the same names and rules for the HTTP query string, the CLI flags and
// the tests. Parsing never throws; every rule broken is an ApiError naming the field, the value
// and the rule.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "api/quality.hpp"

namespace swatchd::api {

enum class Tonemap { PbrNeutral, Aces, None };
enum class Format { Png, Exr };
enum class Layout { Sheet, Json };
enum class Model { Physical, Gltf };

struct Background {
  // Pattern: a high-contrast coloured test card behind the sphere (judging refraction: which way
  // is up, how far lines bend). Checker and Pattern are the plane z = -3 (see scene.glsl).
  enum class Kind { Checker, Environment, Transparent, Color, Pattern };
  Kind kind = Kind::Checker;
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

struct SwatchOptions {
  std::vector<IorChoice> iors{IorChoice{}};
  std::vector<MaterialSelector> materials;  // empty = all, in glTF order
  int size = 256;
  std::string environment = "studio";
  Background background;
  Tonemap tonemap = Tonemap::PbrNeutral;
  Format format = Format::Png;
  Layout layout = Layout::Sheet;
  Model model = Model::Physical;
  bool strict = false;
  Quality quality;  // quality= preset, then any explicit knob (samples=, aa=, ...)
};

using Params = std::vector<std::pair<std::string, std::string>>;

// Every query parameter (CLI flag) name parse_options accepts; api/openapi.yaml documents each.
const std::vector<std::string>& option_names();

// Parses and validates. Unknown parameter names are an error (a typo must not be ignored).
Expected<SwatchOptions> parse_options(const Params& params, const Limits& limits);

const char* to_string(Tonemap);
const char* to_string(Format);
const char* to_string(Layout);
const char* to_string(Model);
std::string to_string(const Background&);

}  // namespace swatchd::api
