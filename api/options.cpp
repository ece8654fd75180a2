#include "api/options.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "api/material.hpp"
#include "api/option_table.hpp"

namespace swatchd::api {
namespace {

constexpr std::size_t kMaxParamLength = 65536;

ApiError malformed(const std::string& field, const std::string& detail) {
  return make_error(ErrorCode::MalformedOption, field + ": " + detail, field);
}
ApiError invalid(const std::string& field, const std::string& detail) {
  return make_error(ErrorCode::InvalidOption, field + ": " + detail, field);
}

// Quotes a user value for an error message, shortened so a 1 MB value never echoes back whole.
std::string quote(const std::string& v) {
  std::string s = v.size() > 40 ? v.substr(0, 40) + "..." : v;
  std::string out = "'";
  for (char c : s) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out + "'";
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// A JSON-style decimal number: no "nan", "inf", hex or leading '+'. Out-of-range literals
// (1e400) are reported as overflow, not silently turned into infinity.
Expected<double> parse_number(const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  if (t.empty()) return malformed(field, "empty value; expected a number");
  for (char c : t) {
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == 'e' ||
          c == 'E' || c == '+')) {
      if (t == "NaN" || t == "nan" || t == "Infinity" || t == "inf" || t == "-Infinity")
        return invalid(field, quote(t) + " is not finite; every value must be a finite number");
      return malformed(field, quote(t) + " is not a number");
    }
  }
  double v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec == std::errc::result_out_of_range) {
    // Distinguish overflow (1e400 -> infinity) from underflow (1e-400 -> 0).
    const auto epos = t.find_first_of("eE");
    const bool overflow = epos != std::string::npos && t.find('-', epos) == std::string::npos;
    if (overflow)
      return invalid(field, quote(t) + " overflows a double to infinity; values must be finite");
    return invalid(field, quote(t) + " underflows a double; write 0 or a representable value");
  }
  if (r.ec != std::errc() || r.ptr != t.data() + t.size())
    return malformed(field, quote(t) + " is not a number");
  if (!std::isfinite(v)) return invalid(field, quote(t) + " is not finite");
  return v;
}

Expected<int> parse_int(const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  int v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    return malformed(field, quote(t) + " is not an integer");
  return v;
}

Expected<std::vector<IorChoice>> parse_iors(const std::string& text, const Limits& limits) {
  const std::string field = "ior";
  if (trim(text).empty())
    return invalid(field, "the list is empty; give numbers (0 or >= 1) or 'material'");
  const auto items = split_commas(text);
  if (static_cast<int>(items.size()) > limits.max_ior_values)
    return make_error(ErrorCode::LimitExceeded,
                      "ior: " + std::to_string(items.size()) + " values given; at most " +
                          std::to_string(limits.max_ior_values) + " per request",
                      field);
  std::vector<IorChoice> out;
  for (const auto& raw : items) {
    const std::string item = trim(raw);
    if (item == "material") {
      out.push_back(IorChoice{true, 0});
      continue;
    }
    auto v = parse_number(field, item);
    if (!v) return v.error();
    const double ior = *v;
    if (ior == 0 && std::signbit(ior))
      return invalid(field, quote(item) +
                                " is negative zero, which is not allowed: "
                                "KHR_materials_ior allows 0 (the infinite-IOR mode) or "
                                "finite values >= 1; write 0");
    if (!is_valid_ior(ior))
      return invalid(field, quote(item) +
                                " is not a valid index of refraction: KHR_materials_ior allows 0 "
                                "(the infinite-IOR mode) or finite values >= 1");
    out.push_back(IorChoice{false, ior});
  }
  return out;
}

Expected<std::vector<MaterialSelector>> parse_materials(const std::string& text,
                                                        const Limits& limits) {
  const std::string field = "material";
  if (trim(text).empty()) return invalid(field, "the list is empty; give indices or names");
  const auto items = split_commas(text);
  if (static_cast<int>(items.size()) > limits.max_materials)
    return make_error(ErrorCode::LimitExceeded,
                      "material: at most " + std::to_string(limits.max_materials) + " entries",
                      field);
  std::vector<MaterialSelector> out;
  for (const auto& raw : items) {
    const std::string item = trim(raw);
    if (item.empty()) return invalid(field, "an entry is empty");
    bool digits = true;
    for (char c : item) digits = digits && std::isdigit(static_cast<unsigned char>(c));
    MaterialSelector sel;
    if (digits) {
      auto v = parse_int(field, item);
      if (!v) return invalid(field, quote(item) + " is too large to be a material index");
      sel.index = *v;
    } else {
      sel.name = item;
    }
    out.push_back(sel);
  }
  return out;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The kind of each word of the table's background row, in its order.
constexpr Background::Kind kBackgroundKinds[] = {
    Background::Kind::Checker, Background::Kind::Pattern, Background::Kind::Environment,
    Background::Kind::Transparent};
static_assert(std::size(kBackgroundKinds) == std::size(option_words::kBackground));

Expected<Background> parse_background(const std::string& text) {
  const OptionSpec& spec = option("background");
  Background b;
  if (const int i = choice_index(spec, text); i >= 0) {
    b.kind = kBackgroundKinds[i];
  } else if (text.size() == 7 && text[0] == '#') {
    b.kind = Background::Kind::Color;
    for (int c = 0; c < 3; ++c) {
      const int hi = hex_digit(text[1 + 2 * c]), lo = hex_digit(text[2 + 2 * c]);
      if (hi < 0 || lo < 0)
        return invalid("background", quote(text) + " is not a #rrggbb colour (hex digits)");
      b.srgb[c] = static_cast<float>(hi * 16 + lo) / 255.0f;
    }
  } else {
    return invalid("background", quote(text) + " is not one of " + choice_list(spec) +
                                     " or #rrggbb (in a URL, write # as %23)");
  }
  return b;
}

// The index of `text` among a Choice option's words (its C++ enum value).
Expected<int> parse_choice(const OptionSpec& spec, const std::string& text) {
  const int i = choice_index(spec, text);
  if (i < 0)
    return invalid(std::string(spec.name), quote(text) + " is not one of " + choice_list(spec));
  return i;
}

template <class E>
Expected<E> parse_enum(const std::string& name, const std::string& text) {
  auto i = parse_choice(option(name), text);
  if (!i) return i.error();
  return static_cast<E>(*i);
}

// An Integer option within its range; the range error names the option's help as the rule.
Expected<int> parse_ranged(const std::string& name, const std::string& text) {
  const OptionSpec& spec = option(name);
  auto v = parse_int(name, text);
  if (!v) return v.error();
  if (*v < spec.range.min || *v > spec.range.max)
    return invalid(name, quote(text) + " is out of range: " + std::string(spec.help) + ", " +
                             std::to_string(spec.range.min) + " to " +
                             std::to_string(spec.range.max));
  return *v;
}

// A Number option: finite and within its range (a non-finite value is a 422, like a range).
Expected<double> parse_ranged_number(const std::string& name, const std::string& text) {
  const OptionSpec& spec = option(name);
  std::string word;
  for (char c : trim(text)) word += char(std::tolower(static_cast<unsigned char>(c)));
  if (!word.empty() && (word[0] == '-' || word[0] == '+')) word.erase(0, 1);
  if (word == "nan" || word == "inf" || word == "infinity")
    return invalid(name, quote(text) + " is not finite; give a finite number of degrees");
  auto v = parse_number(name, text);
  if (!v) return v.error();
  if (*v < double(spec.range.min) || *v > double(spec.range.max))
    return invalid(name, quote(text) + " is out of range: " + std::string(spec.help) + ", " +
                             std::to_string(spec.range.min) + " to " +
                             std::to_string(spec.range.max));
  return *v;
}

// Sets one quality knob (applied over the preset, after every other option).
Status apply_knob(Quality& q, const std::string& name, const std::string& value) {
  if (name == "integrator" || name == "lighting" || name == "precision") {
    auto i = parse_choice(option(name), value);
    if (!i) return i.error();
    if (name == "integrator") q.integrator = static_cast<Integrator>(*i);
    if (name == "lighting") q.lighting = static_cast<Lighting>(*i);
    if (name == "precision") q.precision = static_cast<Precision>(*i);
    return ok_status();
  }
  auto v = parse_ranged(name, value);
  if (!v) return v.error();
  // The integer knobs that are plain fields of Quality.
  static const std::map<std::string, int Quality::*, std::less<>> fields = {
      {"aa", &Quality::aa},
      {"env_width", &Quality::env_width},
      {"prefilter_samples", &Quality::prefilter_samples},
      {"specular_levels", &Quality::specular_levels},
      {"bounces", &Quality::bounces},
      {"transmission_samples", &Quality::transmission_samples}};
  if (auto f = fields.find(name); f != fields.end()) {
    q.*(f->second) = *v;
  } else if (name == "samples") {
    q.samples = *v;
    q.target_error = 0;  // an explicit count is exact, not progressive
  } else if (name == "seed") {
    q.seed = static_cast<unsigned>(*v);
  } else {
    return make_error(ErrorCode::Internal, name + ": a quality knob that is not applied", name);
  }
  return ok_status();
}

// The Integer options that are plain fields of SwatchOptions.
const std::map<std::string, int SwatchOptions::*, std::less<>>& integer_fields() {
  static const std::map<std::string, int SwatchOptions::*, std::less<>> fields = {
      {"size", &SwatchOptions::size},
      {"png_compression", &SwatchOptions::png_compression},
      {"webp_quality", &SwatchOptions::webp_quality},
      {"jpeg_quality", &SwatchOptions::jpeg_quality},
      {"avif_quality", &SwatchOptions::avif_quality},
      {"timeout_ms", &SwatchOptions::timeout_ms}};
  return fields;
}

bool valid_environment_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

const std::vector<std::string>& option_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const OptionSpec& o : kOptionTable) out.emplace_back(o.name);
    return out;
  }();
  return names;
}

Expected<SwatchOptions> parse_options(const Params& params, const Limits& limits) {
  static const std::set<std::string> known(option_names().begin(), option_names().end());
  Params knobs;  // quality knobs, applied over the preset after the loop
  SwatchOptions o;
  std::set<std::string> seen;
  for (const auto& [name, value] : params) {
    if (!known.count(name)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      return invalid(name.size() > 40 ? name.substr(0, 40) : name,
                     "unknown parameter " + quote(name) + "; known parameters: " + list);
    }
    if (!seen.insert(name).second)
      return malformed(name, "given more than once; give it once (lists are comma-separated)");
    if (value.size() > kMaxParamLength)
      return make_error(ErrorCode::LimitExceeded,
                        name + ": value longer than " + std::to_string(kMaxParamLength) + " bytes",
                        name);

    if (auto f = integer_fields().find(name); f != integer_fields().end()) {
      auto v = parse_ranged(name, value);
      if (!v) return v.error();
      o.*(f->second) = *v;
    } else if (name == "ior") {
      auto v = parse_iors(value, limits);
      if (!v) return v.error();
      o.iors = std::move(*v);
    } else if (name == "material") {
      auto v = parse_materials(value, limits);
      if (!v) return v.error();
      o.materials = std::move(*v);
    } else if (name == "environment") {
      if (!valid_environment_name(value))
        return invalid(
            name, quote(value) + " is not an environment name (1-64 letters, digits, '_' or '-')");
      o.environment = value;
    } else if (name == "environment_rotation") {
      auto v = parse_ranged_number(name, value);
      if (!v) return v.error();
      o.environment_rotation = *v == 0 ? 0.0 : *v;  // -0 is 0
    } else if (name == "background") {
      auto v = parse_background(value);
      if (!v) return v.error();
      o.background = *v;
    } else if (name == "tonemap") {
      auto v = parse_enum<Tonemap>(name, value);
      if (!v) return v.error();
      o.tonemap = *v;
    } else if (name == "format") {
      auto v = parse_enum<Format>(name, value);
      if (!v) return v.error();
      o.format = *v;
    } else if (name == "layout") {
      auto v = parse_enum<Layout>(name, value);
      if (!v) return v.error();
      o.layout = *v;
    } else if (name == "model") {
      auto v = parse_enum<Model>(name, value);
      if (!v) return v.error();
      o.model = *v;
    } else if (name == "strict") {
      auto v = parse_choice(option(name), value);
      if (!v) return v.error();
      o.strict = option(name).choices[*v] == "true";
    } else if (name == "quality") {
      auto q = quality_preset(value);
      if (!q) return q.error();
      o.quality = *q;
    } else if (option(name).knob) {
      knobs.push_back({name, value});
    } else {
      return make_error(ErrorCode::Internal, name + ": in the option table, but not parsed", name);
    }
  }
  for (const auto& [name, value] : knobs) {
    if (auto s = apply_knob(o.quality, name, value); !s) return s.error();
    if (o.quality.preset.find('+') == std::string::npos) o.quality.preset += "+custom";
  }
  if (o.format == Format::Jpeg && o.background.kind == Background::Kind::Transparent)
    return invalid("format",
                   "format=jpeg has no alpha channel, and background=transparent needs one: use "
                   "format=png, webp or avif, or an opaque background");
  const std::uint64_t swatches_per_material = o.iors.size();
  const std::uint64_t pixels = swatches_per_material * std::uint64_t(o.size) * o.size;
  if (pixels > limits.max_output_pixels)
    return make_error(ErrorCode::LimitExceeded,
                      "size x size x IOR count = " + std::to_string(pixels) +
                          " pixels per material, over the limit of " +
                          std::to_string(limits.max_output_pixels),
                      "size");
  return o;
}

const char* to_string(Tonemap t) {
  return option_words::kTonemap[static_cast<int>(t)].data();
}
const char* to_string(Format f) {
  return option_words::kFormat[static_cast<int>(f)].data();
}
const char* to_string(Layout l) {
  return option_words::kLayout[static_cast<int>(l)].data();
}
const char* to_string(Model m) {
  return option_words::kModel[static_cast<int>(m)].data();
}
std::string to_string(const Background& b) {
  if (b.kind == Background::Kind::Color) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", int(std::lround(b.srgb[0] * 255)),
                  int(std::lround(b.srgb[1] * 255)), int(std::lround(b.srgb[2] * 255)));
    return buf;
  }
  for (std::size_t i = 0; i < std::size(kBackgroundKinds); ++i) {
    if (kBackgroundKinds[i] == b.kind) return std::string(option_words::kBackground[i]);
  }
  return "?";
}

}  // namespace swatchd::api
