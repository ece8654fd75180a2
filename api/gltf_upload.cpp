// load_gltf: glTF / GLB upload bytes -> validated swatch materials (see api/gltf_upload.hpp).
//
// Order of work, each step bounding what the next may see (threats T1-T7 of
// shared/research/reliability.md):
//   1. GLB container checked here with exact, overflow-free arithmetic (T3: tinygltf 2.7.0
//      misses the +8 of the BIN chunk header; we never hand it a GLB at all).
//   2. JSON nesting depth pre-scanned, iteratively, before any parser recurses (T2).
//   3. JSON parsed by nlohmann (iterative parser), then everything the swatch keeps is validated
//      here: uris (T1), image bufferView ranges against their buffer (T4), material factors,
//      texture indices, extensionsRequired.
//   4. The document is reduced to asset, extensions lists, materials, textures, samplers,
//      images and the bufferViews/buffers images live in (re-indexed). Every uri written by the
//      uploader is replaced by an internal key before tinygltf sees the document, so tinygltf's
//      urldecode / path joining never runs on upload text, and its file-system callbacks serve
//      only an in-memory table (gltf_tinygltf.cpp). tinygltf then parses the reduced document as
//      a second, independent structural check and loads image bytes through a stub loader that
//      copies and never decodes (T6, T7). It runs inside try/catch(...) (T5).
//   5. Materials are extracted from the JSON (not from tinygltf::Material): tinygltf 2.7.0
//      silently falls back to defaults on a wrong type ("roughnessFactor": "1") and keeps
//      arrays of any length, which would make "reject what the schema forbids" impossible,
//      and it knows no JSON pointers.
//
// Value policy: REJECT, never clamp. A factor the glTF 2.0 schema (or the schema of an extension
// we read) forbids - out of range, non-finite, wrong type, wrong arity - is an InvalidGltf error
// whose detail names the field, the value and the rule, and whose pointer is the JSON pointer of
// the field (/materials/2/pbrMetallicRoughness/roughnessFactor). Values that are valid but too
// large for the renderer's float (specularColorFactor 1e300) are rejected too, as they cannot be
// represented; so is an attenuationDistance below FLT_MIN (it would become 0). Extensions read
// and validated, with their schema rules:
//   KHR_materials_emissive_strength  emissiveStrength >= 0
//   KHR_materials_ior                ior = 0 or >= 1
//   KHR_materials_specular           specularFactor [0,1], specularColorFactor >= 0 (x3), 2
//   textures KHR_materials_transmission       transmissionFactor [0,1], transmissionTexture
//   KHR_materials_volume             thicknessFactor >= 0, thicknessTexture, attenuationDistance >
//   0
//                                    (absent = +inf), attenuationColor [0,1] (x3); volume = true
//   KHR_materials_dispersion         dispersion >= 0
//   KHR_materials_clearcoat          clearcoatFactor [0,1], clearcoatRoughnessFactor [0,1],
//   textures
//                                    clearcoat / clearcoatRoughness / clearcoatNormal (with scale)
//   KHR_materials_iridescence        iridescenceFactor [0,1], iridescenceIor >= 1, thickness
//   minimum
//                                    and maximum >= 0 (minimum > maximum is allowed: the spec only
//                                    interpolates between them), 2 textures
//   KHR_materials_sheen              sheenColorFactor [0,1] (x3), sheenRoughnessFactor [0,1], 2
//   textures KHR_texture_transform            on every textureInfo: offset number[2], rotation,
//   scale number[2]
//                                    (any finite float), texCoord integer >= 0 (kept apart from the
//                                    textureInfo's texCoord: TextureTransform::tex_coord, -1 =
//                                    none)
// Samplers: magFilter, minFilter, wrapS, wrapT must be glTF's enum values (SamplerSpec).
// Other material extensions are listed in Material::extensions with an extension_not_rendered
// warning; other textureInfo extensions get that warning too.
//
// Spec conflicts that still render (per-material warnings, with the extension's pointer):
//   - KHR_materials_ior / specular / dispersion with KHR_materials_unlit: unlit wins, the values
//     are kept but have no effect (ior_with_unlit, specular_with_unlit, dispersion_with_unlit).
//   - ... with KHR_materials_pbrSpecularGlossiness (ior_with_spec_gloss, specular_with_spec_gloss,
//     dispersion_with_spec_gloss).
//   - KHR_materials_pbrSpecularGlossiness itself is not supported: the swatch shows the
//     material's pbrMetallicRoughness fallback (spec_gloss_not_supported).
//   - KHR_materials_dispersion without KHR_materials_volume (dispersion_without_volume): the
//     spec builds dispersion on the volume; Material::dispersion is set to 0.
//   - KHR_materials_volume without KHR_materials_transmission (volume_without_transmission):
//     nothing enters an opaque surface, so the volume has no effect.
//   - ior = 0 on a volumetric material (volume with thicknessFactor > 0; ior_zero_with_volume):
//     KHR_materials_specular calls the ior = 0 conversion incompatible with volumes; rendered as
//     written. (Transmission on a metal, metallic = 1, is valid and not warned about: the metal
//     simply hides it.)
//
// extensionsRequired: kLookExtensions are drawn; kIgnorableExtensions (meshes, instancing,
// lights, animation, variants, metadata) only add an asset warning required_extension_ignored
// naming the extension and why; anything else - KHR_materials_pbrSpecularGlossiness,
// KHR_materials_anisotropy, KHR_materials_diffuse_transmission, KHR_texture_basisu,
// EXT_texture_webp, unknown names - is UnsupportedExtension (422) naming it.
//
// Missing resources are warnings, never errors: an image whose file (or buffer) is not in the
// upload is available=false (image_missing / image_buffer_missing / image_format_unsupported),
// every material slot sampling it is cleared with texture_missing (drop_unavailable_textures),
// and a buffer only meshes use is not needed at all (mesh_buffers_not_needed).
#include "api/gltf_upload.hpp"

#include "api/base64.hpp"
#include "api/percent_encoding.hpp"

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <new>
#include <optional>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/gltf_tinygltf.hpp"

namespace swatchd::api {
namespace {

using json = nlohmann::json;
using gltf_detail::sanitize_text;
using Err = std::optional<ApiError>;

int json_depth_view(std::string_view text, int limit);

#define SWATCHD_TRY(expr)      \
  do {                         \
    if (auto err_ = (expr)) {  \
      return std::move(*err_); \
    }                          \
  } while (0)

// ---- extension policy ------------------------------------------------------------------------

// Extensions that change how a material looks and that the swatch renders: allowed in
// extensionsRequired. A required extension the renderer does not draw is refused, as glTF 2.0
// section 3.12 says. Grow this list as the renderer grows.
constexpr std::string_view kLookExtensions[] = {
    "KHR_materials_ior",          "KHR_materials_specular",
    "KHR_materials_unlit",        "KHR_materials_emissive_strength",
    "KHR_materials_transmission", "KHR_materials_volume",
    "KHR_materials_dispersion",   "KHR_materials_clearcoat",
    "KHR_materials_iridescence",  "KHR_materials_sheen",
    "KHR_texture_transform",
};
// Extensions that only concern what a sphere swatch never processes (meshes, instancing, lights,
// animation, variant mappings, metadata): when required they are an asset warning
// (required_extension_ignored), never a refusal. Each with the reason given in the warning.
struct IgnorableExtension {
  std::string_view name;
  std::string_view why;
};
constexpr IgnorableExtension kIgnorableExtensions[] = {
    {"KHR_draco_mesh_compression", "it compresses mesh data, and a swatch never reads meshes"},
    {"EXT_meshopt_compression",
     "it compresses mesh and animation data, and a swatch never reads them"},
    {"KHR_mesh_quantization", "it encodes mesh attributes, and a swatch never reads meshes"},
    {"EXT_mesh_gpu_instancing", "it instances meshes, and a swatch never reads meshes"},
    {"KHR_lights_punctual", "it adds scene lights, and a swatch is lit by its own environment"},
    {"KHR_materials_variants",
     "it maps alternative materials onto mesh primitives, and every material is swatched anyway"},
    {"KHR_animation_pointer", "it animates properties, and a swatch shows the static values"},
    {"KHR_xmp_json_ld", "it carries metadata only"},
    {"KHR_xmp", "it carries metadata only"},
};
const IgnorableExtension* find_ignorable(std::string_view name) {
  for (const auto& e : kIgnorableExtensions) {
    if (e.name == name) return &e;
  }
  return nullptr;
}
constexpr std::string_view kSpecGloss = "KHR_materials_pbrSpecularGlossiness";
constexpr std::string_view kUnlit = "KHR_materials_unlit";
constexpr std::string_view kIor = "KHR_materials_ior";
constexpr std::string_view kSpecular = "KHR_materials_specular";
constexpr std::string_view kEmissiveStrength = "KHR_materials_emissive_strength";
constexpr std::string_view kTransmission = "KHR_materials_transmission";
constexpr std::string_view kVolume = "KHR_materials_volume";
constexpr std::string_view kDispersion = "KHR_materials_dispersion";
constexpr std::string_view kClearcoat = "KHR_materials_clearcoat";
constexpr std::string_view kIridescence = "KHR_materials_iridescence";
constexpr std::string_view kSheen = "KHR_materials_sheen";
constexpr std::string_view kTextureTransform = "KHR_texture_transform";

template <std::size_t N>
bool contains(const std::string_view (&list)[N], std::string_view name) {
  return std::find(std::begin(list), std::end(list), name) != std::end(list);
}

// ---- small helpers ---------------------------------------------------------------------------

// RFC 6901 reference token.
std::string ptr_token(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}
std::string at(const std::string& base, std::string_view key) {
  return base + "/" + ptr_token(key);
}
std::string at(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

// A JSON value as it may appear in an error detail: compact, printable, short.
std::string show(const json& v) {
  std::string text;
  try {
    text = v.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
  } catch (...) {
    text = "?";
  }
  return sanitize_text(text, 60);
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string bound(double v) {
  return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : show(json(v));
}

std::string show_uri(const std::string& uri) {
  if (lower(std::string_view(uri).substr(0, 5)) == "data:") {
    const auto comma = uri.find(',');
    return sanitize_text(uri.substr(0, comma == std::string::npos ? 40 : comma + 1), 60) + "...";
  }
  return sanitize_text(uri, 80);
}

ApiError invalid(const std::string& pointer, std::string detail) {
  return make_error(ErrorCode::InvalidGltf, std::move(detail), {}, pointer);
}
ApiError unsafe(const std::string& pointer, const std::string& uri, const std::string& rule) {
  return make_error(ErrorCode::UnsafeUri,
                    "uri \"" + show_uri(uri) + "\" at " + pointer + ": " + rule, {}, pointer);
}
ApiError malformed(std::string detail) {
  return make_error(ErrorCode::MalformedUpload, std::move(detail));
}

const json* member(const json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

// ---- JSON number / index reading -------------------------------------------------------------

// A JSON number as a finite double. (nlohmann refuses 1e999 at parse time; this also covers
// anything built in memory.)
Err as_number(const json& v, const std::string& pointer, std::string_view name, double& out) {
  if (!v.is_number()) {
    return invalid(pointer, std::string(name) + " = " + show(v) + " is not a number");
  }
  out = v.get<double>();
  if (!std::isfinite(out)) {
    return invalid(pointer, std::string(name) + " = " + show(v) + " is not finite");
  }
  return std::nullopt;
}

// A non-negative integer <= max. Integral floats (1.0) are accepted, as the validator does.
Err as_uint(const json& v, const std::string& pointer, std::string_view name, std::uint64_t max,
            std::uint64_t& out) {
  if (v.is_number_unsigned()) {
    out = v.get<std::uint64_t>();
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < 0) {
      return invalid(pointer,
                     std::string(name) + " = " + show(v) + " is negative; it must be >= 0");
    }
    out = static_cast<std::uint64_t>(i);
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!(d >= 0.0)) {
      return invalid(pointer, std::string(name) + " = " + show(v) + " must be an integer >= 0");
    }
    if (d != std::floor(d) || d > 9007199254740992.0) {  // 2^53: exact integers only
      return invalid(pointer, std::string(name) + " = " + show(v) + " is not an integer");
    }
    out = static_cast<std::uint64_t>(d);
  } else {
    return invalid(pointer, std::string(name) + " = " + show(v) + " is not an integer");
  }
  if (out > max) {
    return invalid(pointer, std::string(name) + " = " + show(v) + " exceeds the maximum " +
                                std::to_string(max));
  }
  return std::nullopt;
}

// An index into an array of `count` entries.
Err as_index(const json& v, const std::string& pointer, std::string_view name, std::size_t count,
             std::string_view what, int& out) {
  std::uint64_t u = 0;
  SWATCHD_TRY(as_uint(v, pointer, name, static_cast<std::uint64_t>(INT32_MAX), u));
  if (u >= count) {
    return invalid(pointer, std::string(name) + " = " + std::to_string(u) + " names no " +
                                std::string(what) + " (the upload has " + std::to_string(count) +
                                ")");
  }
  out = static_cast<int>(u);
  return std::nullopt;
}

// Optional number field in [lo, hi] (hi may be +inf: then it must fit a float).
Err read_factor(const json& obj, const char* key, const std::string& base, double lo, double hi,
                float& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  double d = 0;
  SWATCHD_TRY(as_number(*v, pointer, key, d));
  if (d < lo || d > hi) {
    return invalid(pointer, std::string(key) + " = " + show(*v) + " is outside [" + bound(lo) +
                                ", " + bound(hi) + "]");
  }
  if (std::fabs(d) > FLT_MAX) {
    return invalid(pointer, std::string(key) + " = " + show(*v) + " does not fit a float");
  }
  out = static_cast<float>(d);
  return std::nullopt;
}

// Optional array field of exactly N numbers, each in [lo, hi].
template <std::size_t N>
Err read_factor_array(const json& obj, const char* key, const std::string& base, double lo,
                      double hi, std::array<float, N>& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  if (!v->is_array() || v->size() != N) {
    return invalid(pointer, std::string(key) + " = " + show(*v) + " must be an array of exactly " +
                                std::to_string(N) + " numbers" +
                                (v->is_array() ? " (has " + std::to_string(v->size()) + ")" : ""));
  }
  for (std::size_t i = 0; i < N; ++i) {
    const std::string name = std::string(key) + "[" + std::to_string(i) + "]";
    double d = 0;
    SWATCHD_TRY(as_number((*v)[i], at(pointer, i), name, d));
    if (d < lo || d > hi) {
      return invalid(at(pointer, i), name + " = " + show((*v)[i]) + " is outside [" + bound(lo) +
                                         ", " + bound(hi) + "]");
    }
    if (std::fabs(d) > FLT_MAX) {
      return invalid(at(pointer, i), name + " = " + show((*v)[i]) + " does not fit a float");
    }
    out[i] = static_cast<float>(d);
  }
  return std::nullopt;
}

Err require_object(const json& v, const std::string& pointer, std::string_view name) {
  if (!v.is_object())
    return invalid(pointer, std::string(name) + " = " + show(v) + " is not an object");
  return std::nullopt;
}

// Top-level array of objects (or strings), absent = empty.
Err top_array(const json& root, const char* key, bool of_strings, const json*& out) {
  out = member(root, key);
  if (out == nullptr) return std::nullopt;
  const std::string pointer = at(std::string(), key);
  if (!out->is_array()) return invalid(pointer, std::string(key) + " is not an array");
  for (std::size_t i = 0; i < out->size(); ++i) {
    const json& e = (*out)[i];
    if (of_strings ? !e.is_string() : !e.is_object()) {
      return invalid(at(pointer, i), std::string(key) + "[" + std::to_string(i) + "] = " + show(e) +
                                         (of_strings ? " is not a string" : " is not an object"));
    }
  }
  return std::nullopt;
}
std::size_t count_of(const json* arr) {
  return arr == nullptr ? 0 : arr->size();
}

// ---- uris (T1) -------------------------------------------------------------------------------

struct UriInfo {
  bool is_data = false;
  std::string mime;                      // data: uris
  std::size_t payload_offset = 0;        // data: uris, where the base64 text starts
  std::vector<std::string> lookup_keys;  // relative uris: resource names to try, in order
};

bool is_scheme_char(char c, bool first) {
  if (std::isalpha(static_cast<unsigned char>(c))) return true;
  return !first &&
         (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.');
}

// Accepts only data: (base64, allowed mime) and plain relative paths that stay inside the upload.
Err check_uri(const std::string& uri, const std::string& pointer, bool for_image, UriInfo& out) {
  out = UriInfo{};
  if (uri.empty()) return unsafe(pointer, uri, "an empty uri names no resource");
  if (lower(uri.substr(0, 5)) == "data:") {
    const auto comma = uri.find(',');
    if (comma == std::string::npos) return unsafe(pointer, uri, "a data: uri needs a ','");
    // data:<mime>[;param=value]*;base64,<payload> (RFC 2397, base64 form only)
    const std::string header = lower(std::string_view(uri).substr(5, comma - 5));
    std::vector<std::string> params;
    for (std::size_t start = 0;;) {
      const auto semi = header.find(';', start);
      params.push_back(
          header.substr(start, semi == std::string::npos ? std::string::npos : semi - start));
      if (semi == std::string::npos) break;
      start = semi + 1;
    }
    const std::string mime = params.front();
    if (params.size() < 2 || params.back() != "base64") {
      return unsafe(pointer, uri, "only base64 data: uris are accepted");
    }
    for (std::size_t i = 1; i + 1 < params.size(); ++i) {
      if (params[i].find('=') == std::string::npos) {
        return unsafe(pointer, uri, "malformed data: uri parameter");
      }
    }
    if (for_image) {
      const bool token =
          mime.size() > 6 && mime.compare(0, 6, "image/") == 0 &&
          std::all_of(mime.begin() + 6, mime.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
          });
      if (!token) return unsafe(pointer, uri, "an image data: uri needs an image/* media type");
    } else if (mime != "application/octet-stream" && mime != "application/gltf-buffer") {
      return unsafe(pointer, uri,
                    "a buffer data: uri needs media type application/octet-stream or "
                    "application/gltf-buffer");
    }
    out.is_data = true;
    out.mime = mime;
    out.payload_offset = comma + 1;
    return std::nullopt;
  }

  // Scheme? RFC 3986: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" before any / ? #
  const auto delim = uri.find_first_of(":/?#");
  if (delim != std::string::npos && uri[delim] == ':') {
    bool scheme = delim > 0;
    for (std::size_t i = 0; i < delim && scheme; ++i) scheme = is_scheme_char(uri[i], i == 0);
    if (scheme) {
      return unsafe(pointer, uri,
                    "scheme \"" + sanitize_text(uri.substr(0, delim), 20) +
                        ":\" is not allowed; only data: uris and relative paths inside the upload");
    }
    return unsafe(pointer, uri, "a ':' in the first path segment is not a relative path");
  }
  if (uri.find_first_of("?#") != std::string::npos) {
    return unsafe(pointer, uri, "query and fragment are not allowed in a resource uri");
  }
  const auto decoded = percent_decode(uri);
  if (!decoded) return unsafe(pointer, uri, "malformed percent-encoding");
  for (const std::string* s : {&uri, &*decoded}) {
    if (s->find('\\') != std::string::npos)
      return unsafe(pointer, uri, "backslashes are not allowed");
  }
  for (char c : *decoded) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return unsafe(pointer, uri, "control characters are not allowed");
  }
  if (decoded->front() == '/') {
    return unsafe(pointer, uri, "absolute paths are not allowed; the uri must be relative");
  }
  // Segments of the decoded path: no "..", no empty ones ("a//b"), no ':' (C:, scheme smuggled
  // through %3A).
  std::string normalized;
  std::size_t start = 0;
  while (true) {
    const auto slash = decoded->find('/', start);
    const std::string seg =
        decoded->substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (seg == "..") {
      return unsafe(pointer, uri, "'..' segments (also percent-encoded) are not allowed");
    }
    if (seg.empty()) return unsafe(pointer, uri, "empty path segments are not allowed");
    if (seg.find(':') != std::string::npos) {
      return unsafe(pointer, uri, "':' is not allowed in a relative path");
    }
    if (seg != ".") {
      if (!normalized.empty()) normalized += '/';
      normalized += seg;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (normalized.empty()) return unsafe(pointer, uri, "the uri names no file");
  for (const std::string& key : {*decoded, uri, normalized}) {
    if (std::find(out.lookup_keys.begin(), out.lookup_keys.end(), key) == out.lookup_keys.end()) {
      out.lookup_keys.push_back(key);
    }
  }
  return std::nullopt;
}

const std::string* find_resource(const Upload& upload, const UriInfo& info) {
  for (const auto& key : info.lookup_keys) {
    auto it = upload.resources.find(key);
    if (it != upload.resources.end()) return &it->second;
  }
  return nullptr;
}

// ---- GLB container (T3) ----------------------------------------------------------------------

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;
constexpr std::uint32_t kChunkBin = 0x004E4942;

std::uint32_t le32(const std::string& s, std::size_t offset) {
  const auto b = [&](std::size_t i) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(s[offset + i]));
  };
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24);
}

std::string hex32(std::uint32_t v) {
  static const char* digits = "0123456789ABCDEF";
  std::string out = "0x";
  for (int shift = 28; shift >= 0; shift -= 4) out += digits[(v >> shift) & 0xf];
  return out;
}

struct GlbParts {
  std::string_view json;
  bool has_bin = false;
  std::string_view bin;
};

Expected<GlbParts> parse_glb(const std::string& glb) {
  const std::size_t size = glb.size();
  if (size < 12) {
    return malformed("GLB header truncated: 12 bytes required, " + std::to_string(size) +
                     " present");
  }
  if (le32(glb, 0) != kGlbMagic) return malformed("GLB magic must be \"glTF\"");
  if (const auto version = le32(glb, 4); version != 2) {
    return malformed("GLB version = " + std::to_string(version) + "; only version 2 is supported");
  }
  if (const std::uint64_t length = le32(glb, 8); length != size) {
    return malformed("GLB length field = " + std::to_string(length) + " but the upload is " +
                     std::to_string(size) + " bytes; they must be equal");
  }
  GlbParts parts;
  bool has_json = false;
  std::size_t offset = 12;
  for (std::size_t chunk = 0; offset < size; ++chunk) {
    const std::string which =
        "GLB chunk " + std::to_string(chunk) + " (at byte " + std::to_string(offset) + ")";
    if (size - offset < 8) {
      return malformed(which + ": chunk header truncated, 8 bytes required, " +
                       std::to_string(size - offset) + " present");
    }
    const std::uint64_t length = le32(glb, offset);
    const std::uint32_t type = le32(glb, offset + 4);
    const std::size_t data = offset + 8;
    // size - data cannot underflow: size - offset >= 8 was checked above.
    if (length > size - data) {
      return malformed(which + ": chunk length = " + std::to_string(length) +
                       " runs past the end of the file (" + std::to_string(size - data) +
                       " bytes follow its 8-byte header)");
    }
    if (length % 4 != 0) {
      return malformed(which + ": chunk length = " + std::to_string(length) +
                       " is not a multiple of 4 (chunks must be 4-byte aligned)");
    }
    const std::string_view bytes(glb.data() + data, static_cast<std::size_t>(length));
    if (chunk == 0) {
      if (type != kChunkJson) {
        return malformed(which + ": the first chunk must be JSON (type 0x4E4F534A), found " +
                         hex32(type));
      }
      if (length == 0) return malformed(which + ": the JSON chunk is empty");
      parts.json = bytes;
      has_json = true;
    } else if (type == kChunkJson) {
      return malformed(which + ": a GLB has exactly one JSON chunk");
    } else if (type == kChunkBin) {
      if (parts.has_bin) return malformed(which + ": a GLB has at most one BIN chunk");
      if (chunk != 1)
        return malformed(which + ": the BIN chunk must directly follow the JSON chunk");
      parts.has_bin = true;
      parts.bin = bytes;
    }
    // Chunks of unknown type after the JSON chunk are skipped, as the spec requires.
    offset = data + static_cast<std::size_t>(length);
  }
  if (!has_json) return malformed("GLB has no chunks: a JSON chunk is required");
  // The JSON chunk is padded with spaces (0x20); tolerate the NULs some exporters write.
  while (!parts.json.empty() && parts.json.back() == '\0') parts.json.remove_suffix(1);
  if (parts.json.empty()) return malformed("GLB JSON chunk holds only padding");
  return parts;
}

// ---- materials -------------------------------------------------------------------------------

// textureInfo / normalTextureInfo (scale: any finite number) / occlusionTextureInfo
// (strength: [0, 1]).
enum class Scale { None, NormalScale, OcclusionStrength };

// KHR_texture_transform on one textureInfo (schema: offset number[2], rotation number, scale
// number[2], texCoord integer >= 0; no range on the others, so any finite value that fits a float).
Err read_texture_transform(const json& tt, const std::string& pointer, TextureTransform& out) {
  SWATCHD_TRY(require_object(tt, pointer, kTextureTransform));
  out = TextureTransform{};
  out.present = true;
  SWATCHD_TRY(read_factor_array(tt, "offset", pointer, -HUGE_VAL, HUGE_VAL, out.offset));
  SWATCHD_TRY(read_factor(tt, "rotation", pointer, -HUGE_VAL, HUGE_VAL, out.rotation));
  SWATCHD_TRY(read_factor_array(tt, "scale", pointer, -HUGE_VAL, HUGE_VAL, out.scale));
  if (const json* tc = member(tt, "texCoord")) {
    std::uint64_t u = 0;
    SWATCHD_TRY(as_uint(*tc, at(pointer, "texCoord"), "texCoord", INT32_MAX, u));
    out.tex_coord = static_cast<int>(u);
  }
  return std::nullopt;
}

Err read_texture_info(const json& obj, const char* key, const std::string& base,
                      std::size_t texture_count, Scale scale, TextureRef& out, Warnings& warnings) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  SWATCHD_TRY(require_object(*v, pointer, key));
  const json* index = member(*v, "index");
  if (index == nullptr)
    return invalid(at(pointer, "index"), std::string(key) + ".index is required");
  SWATCHD_TRY(
      as_index(*index, at(pointer, "index"), "index", texture_count, "texture", out.texture));
  if (const json* tc = member(*v, "texCoord")) {
    std::uint64_t u = 0;
    SWATCHD_TRY(as_uint(*tc, at(pointer, "texCoord"), "texCoord", INT32_MAX, u));
    out.tex_coord = static_cast<int>(u);
  }
  if (scale == Scale::NormalScale) {
    SWATCHD_TRY(read_factor(*v, "scale", pointer, -HUGE_VAL, HUGE_VAL, out.scale));
  } else if (scale == Scale::OcclusionStrength) {
    SWATCHD_TRY(read_factor(*v, "strength", pointer, 0.0, 1.0, out.scale));
  }
  if (const json* exts = member(*v, "extensions")) {
    const std::string e = at(pointer, "extensions");
    SWATCHD_TRY(require_object(*exts, e, "extensions"));
    for (const auto& [name, value] : exts->items()) {
      if (name == kTextureTransform) {
        SWATCHD_TRY(read_texture_transform(value, at(e, name), out.transform));
        continue;
      }
      warnings.push_back({"extension_not_rendered",
                          sanitize_text(name, 64) + " on " + key +
                              " is not rendered: the texture is sampled without it",
                          at(e, name)});
    }
  }
  return std::nullopt;
}

// Optional number with an exclusive minimum of 0 (attenuationDistance), kept in double; it must
// still be a normal float (the renderer's precision), so (0, FLT_MIN) and (FLT_MAX, inf) are
// refused too, never rounded to 0 or infinity.
Err read_positive_distance(const json& obj, const char* key, const std::string& base, double& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  double d = 0;
  SWATCHD_TRY(as_number(*v, pointer, key, d));
  if (!(d > 0.0)) {
    return invalid(pointer,
                   std::string(key) + " = " + show(*v) +
                       " must be > 0 (exclusive minimum 0; omit it for an infinite distance)");
  }
  if (d < FLT_MIN || d > FLT_MAX) {
    return invalid(pointer, std::string(key) + " = " + show(*v) +
                                " does not fit a float (it must be in [" + bound(FLT_MIN) + ", " +
                                bound(FLT_MAX) + "])");
  }
  out = d;
  return std::nullopt;
}

Err extract_material(const json& m, std::size_t index, std::size_t texture_count, Material& out) {
  const std::string base = at("/materials", index);
  out = Material{};
  out.index = static_cast<int>(index);
  SWATCHD_TRY(require_object(m, base, "material"));
  Warnings& w = out.warnings;
  auto tex = [&](const json& obj, const char* key, const std::string& p, TextureSlot slot,
                 Scale scale = Scale::None) {
    return read_texture_info(obj, key, p, texture_count, scale, out.texture(slot), w);
  };

  if (const json* name = member(m, "name")) {
    if (!name->is_string())
      return invalid(at(base, "name"), "name = " + show(*name) + " is not a string");
    out.name = name->get<std::string>();
  }
  if (const json* pbr = member(m, "pbrMetallicRoughness")) {
    const std::string p = at(base, "pbrMetallicRoughness");
    SWATCHD_TRY(require_object(*pbr, p, "pbrMetallicRoughness"));
    SWATCHD_TRY(read_factor_array(*pbr, "baseColorFactor", p, 0.0, 1.0, out.base_color));
    SWATCHD_TRY(read_factor(*pbr, "metallicFactor", p, 0.0, 1.0, out.metallic));
    SWATCHD_TRY(read_factor(*pbr, "roughnessFactor", p, 0.0, 1.0, out.roughness));
    SWATCHD_TRY(tex(*pbr, "baseColorTexture", p, TextureSlot::BaseColor));
    SWATCHD_TRY(tex(*pbr, "metallicRoughnessTexture", p, TextureSlot::MetallicRoughness));
  }
  SWATCHD_TRY(tex(m, "normalTexture", base, TextureSlot::Normal, Scale::NormalScale));
  SWATCHD_TRY(tex(m, "occlusionTexture", base, TextureSlot::Occlusion, Scale::OcclusionStrength));
  SWATCHD_TRY(tex(m, "emissiveTexture", base, TextureSlot::Emissive));
  SWATCHD_TRY(read_factor_array(m, "emissiveFactor", base, 0.0, 1.0, out.emissive));

  if (const json* mode = member(m, "alphaMode")) {
    if (!mode->is_string() || (*mode != "OPAQUE" && *mode != "MASK" && *mode != "BLEND")) {
      return invalid(at(base, "alphaMode"),
                     "alphaMode = " + show(*mode) + " must be \"OPAQUE\", \"MASK\" or \"BLEND\"");
    }
  }
  if (member(m, "alphaCutoff") != nullptr) {
    float cutoff = 0.5f;
    SWATCHD_TRY(read_factor(m, "alphaCutoff", base, 0.0, HUGE_VAL, cutoff));
  }
  if (const json* ds = member(m, "doubleSided"); ds != nullptr && !ds->is_boolean()) {
    return invalid(at(base, "doubleSided"), "doubleSided = " + show(*ds) + " is not a boolean");
  }

  const json* exts = member(m, "extensions");
  if (exts == nullptr) return std::nullopt;
  const std::string e = at(base, "extensions");
  SWATCHD_TRY(require_object(*exts, e, "extensions"));
  for (const auto& [name, value] : exts->items()) {
    out.extensions.push_back(name);
    if (!value.is_object()) {
      return invalid(at(e, name), name + " = " + show(value) + " is not an object");
    }
  }
  std::sort(out.extensions.begin(), out.extensions.end());
  for (const auto& name : out.extensions) {
    if (contains(kLookExtensions, name) || name == kSpecGloss) continue;
    w.push_back({"extension_not_rendered",
                 name + " is not rendered yet: the swatch shows the material without it",
                 at(e, name)});
  }
  auto ext_of = [&](std::string_view name) { return member(*exts, std::string(name).c_str()); };

  if (const json* ext = ext_of(kEmissiveStrength)) {
    SWATCHD_TRY(read_factor(*ext, "emissiveStrength", at(e, kEmissiveStrength), 0.0, HUGE_VAL,
                            out.emissive_strength));
  }
  if (const json* ext = ext_of(kIor)) {
    if (const json* ior = member(*ext, "ior")) {
      const std::string p = at(at(e, kIor), "ior");
      double d = 0;
      SWATCHD_TRY(as_number(*ior, p, "ior", d));
      if (!is_valid_ior(d)) {
        return invalid(p, "ior = " + show(*ior) +
                              " is not a valid KHR_materials_ior value: it must be 0 (the "
                              "infinite-IOR mode) or >= 1");
      }
      out.ior = d;
    }
  }
  if (const json* ext = ext_of(kSpecular)) {
    const std::string p = at(e, kSpecular);
    SWATCHD_TRY(read_factor(*ext, "specularFactor", p, 0.0, 1.0, out.specular));
    SWATCHD_TRY(
        read_factor_array(*ext, "specularColorFactor", p, 0.0, HUGE_VAL, out.specular_color));
    SWATCHD_TRY(tex(*ext, "specularTexture", p, TextureSlot::Specular));
    SWATCHD_TRY(tex(*ext, "specularColorTexture", p, TextureSlot::SpecularColor));
  }
  if (const json* ext = ext_of(kTransmission)) {
    const std::string p = at(e, kTransmission);
    SWATCHD_TRY(read_factor(*ext, "transmissionFactor", p, 0.0, 1.0, out.transmission));
    SWATCHD_TRY(tex(*ext, "transmissionTexture", p, TextureSlot::Transmission));
  }
  if (const json* ext = ext_of(kVolume)) {
    const std::string p = at(e, kVolume);
    out.volume = true;
    SWATCHD_TRY(read_factor(*ext, "thicknessFactor", p, 0.0, HUGE_VAL, out.thickness));
    SWATCHD_TRY(tex(*ext, "thicknessTexture", p, TextureSlot::Thickness));
    SWATCHD_TRY(read_positive_distance(*ext, "attenuationDistance", p, out.attenuation_distance));
    SWATCHD_TRY(read_factor_array(*ext, "attenuationColor", p, 0.0, 1.0, out.attenuation_color));
  }
  if (const json* ext = ext_of(kDispersion)) {
    SWATCHD_TRY(read_factor(*ext, "dispersion", at(e, kDispersion), 0.0, HUGE_VAL, out.dispersion));
  }
  if (const json* ext = ext_of(kClearcoat)) {
    const std::string p = at(e, kClearcoat);
    SWATCHD_TRY(read_factor(*ext, "clearcoatFactor", p, 0.0, 1.0, out.clearcoat));
    SWATCHD_TRY(tex(*ext, "clearcoatTexture", p, TextureSlot::Clearcoat));
    SWATCHD_TRY(
        read_factor(*ext, "clearcoatRoughnessFactor", p, 0.0, 1.0, out.clearcoat_roughness));
    SWATCHD_TRY(tex(*ext, "clearcoatRoughnessTexture", p, TextureSlot::ClearcoatRoughness));
    SWATCHD_TRY(
        tex(*ext, "clearcoatNormalTexture", p, TextureSlot::ClearcoatNormal, Scale::NormalScale));
  }
  if (const json* ext = ext_of(kIridescence)) {
    const std::string p = at(e, kIridescence);
    SWATCHD_TRY(read_factor(*ext, "iridescenceFactor", p, 0.0, 1.0, out.iridescence));
    SWATCHD_TRY(tex(*ext, "iridescenceTexture", p, TextureSlot::Iridescence));
    SWATCHD_TRY(read_factor(*ext, "iridescenceIor", p, 1.0, HUGE_VAL, out.iridescence_ior));
    SWATCHD_TRY(read_factor(*ext, "iridescenceThicknessMinimum", p, 0.0, HUGE_VAL,
                            out.iridescence_thickness_min));
    SWATCHD_TRY(read_factor(*ext, "iridescenceThicknessMaximum", p, 0.0, HUGE_VAL,
                            out.iridescence_thickness_max));
    SWATCHD_TRY(tex(*ext, "iridescenceThicknessTexture", p, TextureSlot::IridescenceThickness));
  }
  if (const json* ext = ext_of(kSheen)) {
    const std::string p = at(e, kSheen);
    SWATCHD_TRY(read_factor_array(*ext, "sheenColorFactor", p, 0.0, 1.0, out.sheen_color));
    SWATCHD_TRY(tex(*ext, "sheenColorTexture", p, TextureSlot::SheenColor));
    SWATCHD_TRY(read_factor(*ext, "sheenRoughnessFactor", p, 0.0, 1.0, out.sheen_roughness));
    SWATCHD_TRY(tex(*ext, "sheenRoughnessTexture", p, TextureSlot::SheenRoughness));
  }

  // Spec conflicts that still render.
  out.unlit = ext_of(kUnlit) != nullptr;
  out.spec_gloss = ext_of(kSpecGloss) != nullptr;
  const bool has_ior = ext_of(kIor) != nullptr;
  const bool has_specular = ext_of(kSpecular) != nullptr;
  const bool has_dispersion = ext_of(kDispersion) != nullptr;
  auto warn = [&](const char* code, std::string_view ext, std::string detail) {
    w.push_back(
        Warning{code, "material " + std::to_string(index) + ": " + std::move(detail), at(e, ext)});
  };
  if (out.unlit) {
    if (has_ior) {
      warn(
          "ior_with_unlit", kIor,
          "KHR_materials_ior has no effect on a KHR_materials_unlit material (the spec forbids the "
          "combination); the swatch shows the unlit base colour");
    }
    if (has_specular) {
      warn("specular_with_unlit", kSpecular,
           "KHR_materials_specular has no effect on a KHR_materials_unlit material; the swatch "
           "shows "
           "the unlit base colour");
    }
    if (has_dispersion) {
      warn("dispersion_with_unlit", kDispersion,
           "KHR_materials_dispersion must not be used with KHR_materials_unlit; the swatch shows "
           "the "
           "unlit base colour");
    }
    if (out.spec_gloss) {
      warn("unlit_with_spec_gloss", kSpecGloss,
           "KHR_materials_pbrSpecularGlossiness together with KHR_materials_unlit: unlit wins");
    }
  }
  if (out.spec_gloss) {
    if (has_ior) {
      warn(
          "ior_with_spec_gloss", kIor,
          "KHR_materials_ior must not be used with KHR_materials_pbrSpecularGlossiness; the swatch "
          "renders the pbrMetallicRoughness fallback with this IOR");
    }
    if (has_specular) {
      warn("specular_with_spec_gloss", kSpecular,
           "KHR_materials_specular must not be used with KHR_materials_pbrSpecularGlossiness; the "
           "swatch renders the pbrMetallicRoughness fallback with it");
    }
    if (has_dispersion) {
      warn(
          "dispersion_with_spec_gloss", kDispersion,
          "KHR_materials_dispersion must not be used with KHR_materials_pbrSpecularGlossiness; the "
          "swatch renders the pbrMetallicRoughness fallback with it");
    }
    if (!out.unlit) {
      warn("spec_gloss_not_supported", kSpecGloss,
           std::string("KHR_materials_pbrSpecularGlossiness is not supported; the swatch shows the "
                       "pbrMetallicRoughness ") +
               (member(m, "pbrMetallicRoughness") ? "fallback"
                                                  : "defaults (the material has no fallback)"));
    }
  }
  if (has_dispersion && !out.volume) {
    const json* d = member(*ext_of(kDispersion), "dispersion");
    const std::string dispersion_shown = d != nullptr ? show(*d) : "0 (the default)";
    warn("dispersion_without_volume", kDispersion,
         "KHR_materials_dispersion without KHR_materials_volume: dispersion only applies to "
         "volumes, "
         "so dispersion = " +
             dispersion_shown + " is ignored (rendered as 0)");
    out.dispersion = 0.0f;
  }
  if (out.volume && ext_of(kTransmission) == nullptr &&
      ext_of("KHR_materials_diffuse_transmission") == nullptr) {
    warn("volume_without_transmission", kVolume,
         "KHR_materials_volume without KHR_materials_transmission: the volume spec builds on a "
         "transmissive surface, so nothing enters this one and the volume has no effect");
  }
  if (out.ior == kInfiniteIorMode && out.volume && out.thickness > 0.0f) {
    warn("ior_zero_with_volume", kIor,
         "ior = 0 (the infinite-IOR mode) on a volumetric material (KHR_materials_volume "
         "thicknessFactor "
         "> 0): KHR_materials_specular calls the two incompatible, as the IOR also sets the "
         "refraction; "
         "the swatch renders the ior = 0 mode (Fresnel exactly 1) as written");
  }
  return std::nullopt;
}

// The JSON pointer of a material's textureInfo for a slot (where the texture was named).
std::string slot_pointer(int material, TextureSlot slot) {
  const std::string m = at("/materials", static_cast<std::size_t>(material));
  const std::string e = at(m, "extensions");
  const char* name = texture_slot_name(slot);
  switch (slot) {
    case TextureSlot::BaseColor:
    case TextureSlot::MetallicRoughness:
      return at(at(m, "pbrMetallicRoughness"), name);
    case TextureSlot::Normal:
    case TextureSlot::Occlusion:
    case TextureSlot::Emissive:
      return at(m, name);
    case TextureSlot::Specular:
    case TextureSlot::SpecularColor:
      return at(at(e, kSpecular), name);
    case TextureSlot::Transmission:
      return at(at(e, kTransmission), name);
    case TextureSlot::Thickness:
      return at(at(e, kVolume), name);
    case TextureSlot::Clearcoat:
    case TextureSlot::ClearcoatRoughness:
    case TextureSlot::ClearcoatNormal:
      return at(at(e, kClearcoat), name);
    case TextureSlot::Iridescence:
    case TextureSlot::IridescenceThickness:
      return at(at(e, kIridescence), name);
    case TextureSlot::SheenColor:
    case TextureSlot::SheenRoughness:
      return at(at(e, kSheen), name);
    case TextureSlot::Count:
      break;
  }
  return m;
}

// ---- samplers --------------------------------------------------------------------------------

struct EnumValue {
  int value;
  const char* name;
};
constexpr EnumValue kMagFilters[] = {{SamplerSpec::kNearest, "NEAREST"},
                                     {SamplerSpec::kLinear, "LINEAR"}};
constexpr EnumValue kMinFilters[] = {{SamplerSpec::kNearest, "NEAREST"},
                                     {SamplerSpec::kLinear, "LINEAR"},
                                     {SamplerSpec::kNearestMipmapNearest, "NEAREST_MIPMAP_NEAREST"},
                                     {SamplerSpec::kLinearMipmapNearest, "LINEAR_MIPMAP_NEAREST"},
                                     {SamplerSpec::kNearestMipmapLinear, "NEAREST_MIPMAP_LINEAR"},
                                     {SamplerSpec::kLinearMipmapLinear, "LINEAR_MIPMAP_LINEAR"}};
constexpr EnumValue kWraps[] = {{SamplerSpec::kClampToEdge, "CLAMP_TO_EDGE"},
                                {SamplerSpec::kMirroredRepeat, "MIRRORED_REPEAT"},
                                {SamplerSpec::kRepeat, "REPEAT"}};

template <std::size_t N>
Err read_enum(const json& obj, const char* key, const std::string& base,
              const EnumValue (&allowed)[N], int& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  std::string list;
  for (const auto& a : allowed) {
    list += (list.empty() ? "" : ", ") + std::to_string(a.value) + " (" + a.name + ")";
  }
  std::uint64_t u = 0;
  if (as_uint(*v, pointer, key, INT32_MAX, u)) {
    return invalid(pointer, std::string(key) + " = " + show(*v) + " is not one of " + list);
  }
  for (const auto& a : allowed) {
    if (static_cast<std::uint64_t>(a.value) == u) {
      out = a.value;
      return std::nullopt;
    }
  }
  return invalid(pointer, std::string(key) + " = " + show(*v) + " is not one of " + list);
}

Err extract_sampler(const json& s, std::size_t index, SamplerSpec& out) {
  const std::string p = at("/samplers", index);
  out = SamplerSpec{};
  SWATCHD_TRY(read_enum(s, "magFilter", p, kMagFilters, out.mag_filter));
  SWATCHD_TRY(read_enum(s, "minFilter", p, kMinFilters, out.min_filter));
  SWATCHD_TRY(read_enum(s, "wrapS", p, kWraps, out.wrap_s));
  SWATCHD_TRY(read_enum(s, "wrapT", p, kWraps, out.wrap_t));
  return std::nullopt;
}

// ---- buffers and images ----------------------------------------------------------------------

struct BufferInfo {
  std::uint64_t byte_length = 0;
  enum class Source { None, GlbBin, Data, External } source = Source::None;
  std::string uri;
  UriInfo uri_info;
  bool needed = false;     // an image lives in it
  bool available = false;  // bytes resolved
  std::string decoded;     // data: uri bytes
  std::string_view bytes;  // exactly byte_length bytes when available
};

struct ImageInfo {
  bool via_buffer_view = false;
  int buffer_view = -1;
  std::uint64_t offset = 0, length = 0;
  int buffer = -1;
  std::string uri;
  UriInfo uri_info;
  std::string mime;
};

bool is_png(std::string_view b) {
  return b.size() >= 4 && b.substr(0, 4) == std::string_view("\x89PNG", 4);
}
bool is_jpeg(std::string_view b) {
  return b.size() >= 3 && b.substr(0, 3) == std::string_view("\xFF\xD8\xFF", 3);
}

Expected<Asset> load_impl(const Upload& upload, const Limits& limits) {
  if (upload.document.empty()) return malformed("the upload is empty: no glTF or GLB bytes");

  // 1. Container.
  GlbParts glb;
  const bool is_glb = upload.kind == Upload::Kind::Glb;
  std::string_view text = upload.document;
  if (is_glb) {
    auto parts = parse_glb(upload.document);
    if (!parts) return parts.error();
    glb = parts.value();
    text = glb.json;
  }
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    return malformed(
        "the glTF JSON starts with a byte-order mark; glTF requires UTF-8 without BOM");
  }

  // 2. Depth (T2), before anything recursive sees the text.
  if (json_depth_view(text, limits.max_json_depth) > limits.max_json_depth) {
    return make_error(ErrorCode::LimitExceeded, "JSON nesting depth exceeds max_json_depth = " +
                                                    std::to_string(limits.max_json_depth) +
                                                    " (SWATCHD_MAX_JSON_DEPTH)");
  }

  // 3. Parse.
  json root;
  try {
    root = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/true,
                       /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    return malformed("the glTF JSON does not parse (syntax error at byte " +
                     std::to_string(e.byte) + ")");
  } catch (const json::exception&) {
    return malformed("the glTF JSON does not parse (a number is out of range)");
  }
  if (!root.is_object()) return malformed("the glTF JSON is not an object");

  const json* asset = member(root, "asset");
  if (asset == nullptr) return invalid("/asset", "asset is required");
  SWATCHD_TRY(require_object(*asset, "/asset", "asset"));
  const json* version = member(*asset, "version");
  if (version == nullptr || !version->is_string()) {
    return invalid("/asset/version", "asset.version is required and must be a string");
  }
  if (version->get<std::string>().rfind("2.", 0) != 0) {
    return invalid("/asset/version",
                   "asset.version = " + show(*version) + ": only glTF 2.x is supported");
  }

  const json *materials = nullptr, *textures = nullptr, *samplers = nullptr, *images = nullptr,
             *views = nullptr, *buffers = nullptr, *used = nullptr, *required = nullptr;
  SWATCHD_TRY(top_array(root, "materials", false, materials));
  SWATCHD_TRY(top_array(root, "textures", false, textures));
  SWATCHD_TRY(top_array(root, "samplers", false, samplers));
  SWATCHD_TRY(top_array(root, "images", false, images));
  SWATCHD_TRY(top_array(root, "bufferViews", false, views));
  SWATCHD_TRY(top_array(root, "buffers", false, buffers));
  SWATCHD_TRY(top_array(root, "extensionsUsed", true, used));
  SWATCHD_TRY(top_array(root, "extensionsRequired", true, required));

  Asset out;

  // extensionsRequired.
  for (std::size_t i = 0; i < count_of(required); ++i) {
    const std::string name = (*required)[i].get<std::string>();
    const std::string p = at("/extensionsRequired", i);
    if (contains(kLookExtensions, name)) continue;
    if (const IgnorableExtension* ig = find_ignorable(name)) {
      out.warnings.push_back(Warning{"required_extension_ignored",
                                     "extensionsRequired names " + std::string(ig->name) +
                                         ", which a swatch ignores: " + std::string(ig->why),
                                     p});
      continue;
    }
    return make_error(
        ErrorCode::UnsupportedExtension,
        "extensionsRequired names " + sanitize_text(name, 64) +
            ", which changes how a material looks and is not supported" +
            (name == kSpecGloss ? " (the swatch would show only the pbrMetallicRoughness "
                                  "fallback; convert the asset with KHR_materials_specular "
                                  "and KHR_materials_ior = 0, or do not require it)"
                                : ""),
        {}, p);
  }

  if (count_of(materials) > static_cast<std::size_t>(std::max(limits.max_materials, 0))) {
    return make_error(ErrorCode::LimitExceeded,
                      "the upload has " + std::to_string(count_of(materials)) +
                          " materials; max_materials = " + std::to_string(limits.max_materials) +
                          " (SWATCHD_MAX_MATERIALS)",
                      {}, "/materials");
  }

  // Buffers: structure and uri safety for all of them (an unsafe uri is refused even where the
  // swatch would not read it).
  std::vector<BufferInfo> buf(count_of(buffers));
  for (std::size_t i = 0; i < buf.size(); ++i) {
    const json& b = (*buffers)[i];
    const std::string p = at("/buffers", i);
    const json* len = member(b, "byteLength");
    if (len == nullptr) return invalid(at(p, "byteLength"), "byteLength is required");
    SWATCHD_TRY(as_uint(*len, at(p, "byteLength"), "byteLength", UINT64_MAX, buf[i].byte_length));
    if (buf[i].byte_length < 1) {
      return invalid(at(p, "byteLength"), "byteLength = 0 is below the minimum 1");
    }
    if (const json* uri = member(b, "uri")) {
      if (!uri->is_string())
        return invalid(at(p, "uri"), "uri = " + show(*uri) + " is not a string");
      buf[i].uri = uri->get<std::string>();
      SWATCHD_TRY(check_uri(buf[i].uri, at(p, "uri"), false, buf[i].uri_info));
      buf[i].source =
          buf[i].uri_info.is_data ? BufferInfo::Source::Data : BufferInfo::Source::External;
    } else if (is_glb && i == 0) {
      buf[i].source = BufferInfo::Source::GlbBin;
    }
  }

  // Images: structure, uri safety, bufferView ranges (T4).
  std::vector<ImageInfo> img(count_of(images));
  for (std::size_t i = 0; i < img.size(); ++i) {
    const json& im = (*images)[i];
    const std::string p = at("/images", i);
    const json* uri = member(im, "uri");
    const json* bv = member(im, "bufferView");
    if ((uri != nullptr) == (bv != nullptr)) {
      return invalid(p, "an image needs exactly one of uri and bufferView");
    }
    if (const json* mime = member(im, "mimeType")) {
      if (!mime->is_string())
        return invalid(at(p, "mimeType"), "mimeType = " + show(*mime) + " is not a string");
      img[i].mime = mime->get<std::string>();
    }
    if (uri != nullptr) {
      if (!uri->is_string())
        return invalid(at(p, "uri"), "uri = " + show(*uri) + " is not a string");
      img[i].uri = uri->get<std::string>();
      SWATCHD_TRY(check_uri(img[i].uri, at(p, "uri"), true, img[i].uri_info));
      continue;
    }
    img[i].via_buffer_view = true;
    SWATCHD_TRY(as_index(*bv, at(p, "bufferView"), "bufferView", count_of(views), "bufferView",
                         img[i].buffer_view));
    const std::string vp = at("/bufferViews", static_cast<std::size_t>(img[i].buffer_view));
    const json& view = (*views)[static_cast<std::size_t>(img[i].buffer_view)];
    const json* vb = member(view, "buffer");
    if (vb == nullptr) return invalid(at(vp, "buffer"), "bufferView.buffer is required");
    SWATCHD_TRY(as_index(*vb, at(vp, "buffer"), "buffer", buf.size(), "buffer", img[i].buffer));
    if (const json* off = member(view, "byteOffset")) {
      SWATCHD_TRY(as_uint(*off, at(vp, "byteOffset"), "byteOffset", UINT64_MAX, img[i].offset));
    }
    const json* len = member(view, "byteLength");
    if (len == nullptr) return invalid(at(vp, "byteLength"), "bufferView.byteLength is required");
    SWATCHD_TRY(as_uint(*len, at(vp, "byteLength"), "byteLength", UINT64_MAX, img[i].length));
    if (img[i].length < 1)
      return invalid(at(vp, "byteLength"), "byteLength = 0 is below the minimum 1");
    const std::uint64_t buffer_length = buf[static_cast<std::size_t>(img[i].buffer)].byte_length;
    // Overflow-free: offset <= buffer_length first, then length <= what remains.
    if (img[i].offset >= buffer_length) {
      return invalid(at(vp, "byteOffset"), "byteOffset = " + std::to_string(img[i].offset) +
                                               " is not inside buffer " +
                                               std::to_string(img[i].buffer) + " (byteLength " +
                                               std::to_string(buffer_length) + ")");
    }
    if (img[i].length > buffer_length - img[i].offset) {
      return invalid(at(vp, "byteLength"), "byteOffset " + std::to_string(img[i].offset) +
                                               " + byteLength " + std::to_string(img[i].length) +
                                               " runs past the end of buffer " +
                                               std::to_string(img[i].buffer) + " (byteLength " +
                                               std::to_string(buffer_length) + ")");
    }
    buf[static_cast<std::size_t>(img[i].buffer)].needed = true;
  }

  // Samplers and textures.
  out.samplers.resize(count_of(samplers));
  for (std::size_t i = 0; i < out.samplers.size(); ++i) {
    SWATCHD_TRY(extract_sampler((*samplers)[i], i, out.samplers[i]));
  }
  for (std::size_t i = 0; i < count_of(textures); ++i) {
    const json& t = (*textures)[i];
    const std::string p = at("/textures", i);
    TextureSource ts;
    if (const json* src = member(t, "source")) {
      SWATCHD_TRY(as_index(*src, at(p, "source"), "source", img.size(), "image", ts.image));
    }
    if (const json* s = member(t, "sampler")) {
      SWATCHD_TRY(
          as_index(*s, at(p, "sampler"), "sampler", count_of(samplers), "sampler", ts.sampler));
    }
    out.textures.push_back(ts);
  }

  // Materials.
  out.materials.resize(count_of(materials));
  for (std::size_t i = 0; i < out.materials.size(); ++i) {
    SWATCHD_TRY(extract_material((*materials)[i], i, count_of(textures), out.materials[i]));
  }

  // Buffer bytes, only for buffers images live in.
  for (std::size_t i = 0; i < buf.size(); ++i) {
    BufferInfo& b = buf[i];
    const std::string p = at("/buffers", i);
    if (!b.needed) {
      if (b.source == BufferInfo::Source::External &&
          find_resource(upload, b.uri_info) == nullptr) {
        out.warnings.push_back(Warning{
            "mesh_buffers_not_needed",
            "buffer " + std::to_string(i) + " (\"" + show_uri(b.uri) +
                "\") is not in the upload; only meshes use it, and a swatch does not need meshes",
            at(p, "uri")});
      }
      continue;
    }
    std::string_view bytes;
    switch (b.source) {
      case BufferInfo::Source::None:
        return invalid(at(p, "uri"), "buffer " + std::to_string(i) +
                                         " has no uri; only the first buffer of a GLB may omit it");
      case BufferInfo::Source::GlbBin:
        if (!glb.has_bin) {
          return invalid(p, "buffer 0 refers to the GLB BIN chunk, but the GLB has none");
        }
        bytes = glb.bin;
        break;
      case BufferInfo::Source::Data: {
        auto decoded = base64_decode(std::string_view(b.uri).substr(b.uri_info.payload_offset));
        if (!decoded) return invalid(at(p, "uri"), "the data: uri holds invalid base64");
        b.decoded = std::move(*decoded);
        bytes = b.decoded;
        break;
      }
      case BufferInfo::Source::External: {
        const std::string* res = find_resource(upload, b.uri_info);
        if (res == nullptr) {
          out.warnings.push_back(
              Warning{"image_buffer_missing",
                      "buffer " + std::to_string(i) + " (\"" + show_uri(b.uri) +
                          "\") is not in the upload; the images in it are unavailable",
                      at(p, "uri")});
          continue;
        }
        bytes = *res;
        break;
      }
    }
    if (bytes.size() < b.byte_length) {
      return invalid(at(p, "byteLength"), "byteLength = " + std::to_string(b.byte_length) +
                                              " but the buffer data has only " +
                                              std::to_string(bytes.size()) + " bytes");
    }
    b.bytes = bytes.substr(0, static_cast<std::size_t>(b.byte_length));
    b.available = true;
  }

  // 4. The reduced document tinygltf parses: no uploader uri survives in it.
  json reduced = json::object();
  reduced["asset"] = *asset;
  if (used) reduced["extensionsUsed"] = *used;
  if (required) reduced["extensionsRequired"] = *required;
  if (materials) reduced["materials"] = *materials;
  if (textures) reduced["textures"] = *textures;
  if (samplers) reduced["samplers"] = *samplers;
  std::vector<int> new_buffer(buf.size(), -1);
  std::vector<std::string_view> served;
  json rbuffers = json::array(), rviews = json::array(), rimages = json::array();
  for (std::size_t i = 0; i < img.size(); ++i) {
    json im = (*images)[i];
    im.erase("uri");
    im.erase("bufferView");
    const ImageInfo& info = img[i];
    if (info.via_buffer_view && buf[static_cast<std::size_t>(info.buffer)].available) {
      int& nb = new_buffer[static_cast<std::size_t>(info.buffer)];
      if (nb < 0) {
        nb = static_cast<int>(served.size());
        const BufferInfo& b = buf[static_cast<std::size_t>(info.buffer)];
        served.push_back(b.bytes);
        rbuffers.push_back(
            {{"byteLength", b.byte_length}, {"uri", gltf_detail::buffer_key(served.size() - 1)}});
      }
      rviews.push_back({{"buffer", nb}, {"byteOffset", info.offset}, {"byteLength", info.length}});
      im["bufferView"] = rviews.size() - 1;
    } else {
      im["uri"] =
          "swatchd-image-" + std::to_string(i);  // never loaded (TINYGLTF_NO_EXTERNAL_IMAGE)
    }
    rimages.push_back(std::move(im));
  }
  if (!rbuffers.empty()) reduced["buffers"] = std::move(rbuffers);
  if (!rviews.empty()) reduced["bufferViews"] = std::move(rviews);
  if (!rimages.empty()) reduced["images"] = std::move(rimages);

  const auto tiny = gltf_detail::run_tinygltf(reduced.dump(), served);
  if (!tiny.ok) return invalid("", "the glTF parser rejected the document: " + tiny.error);
  if (tiny.materials != out.materials.size() || tiny.textures != out.textures.size() ||
      tiny.images.size() != img.size()) {
    return make_error(ErrorCode::Internal,
                      "the glTF parser and the validator disagree on the document");
  }

  // Image sources (never decoded here).
  out.images.resize(img.size());
  for (std::size_t i = 0; i < img.size(); ++i) {
    const ImageInfo& info = img[i];
    ImageSource& src = out.images[i];
    src.pointer = at("/images", i);
    src.mime_type = info.mime;
    if (info.via_buffer_view) {
      if (!buf[static_cast<std::size_t>(info.buffer)].available) continue;  // warned above
      const auto& t = tiny.images[i];
      if (!t.from_buffer_view || t.bytes.size() != info.length) {
        return make_error(ErrorCode::Internal,
                          "image " + std::to_string(i) + " bytes were not loaded");
      }
      src.bytes = t.bytes;
      src.available = true;
    } else if (info.uri_info.is_data) {
      auto decoded = base64_decode(std::string_view(info.uri).substr(info.uri_info.payload_offset));
      if (!decoded) return invalid(at(src.pointer, "uri"), "the data: uri holds invalid base64");
      if (decoded->empty()) return invalid(at(src.pointer, "uri"), "the data: uri holds no bytes");
      src.bytes = std::move(*decoded);
      if (src.mime_type.empty()) src.mime_type = info.uri_info.mime;
      src.available = true;
    } else if (const std::string* res = find_resource(upload, info.uri_info)) {
      src.bytes = *res;
      src.available = true;
    } else {
      out.warnings.push_back(
          Warning{"image_missing",
                  "image " + std::to_string(i) + " (\"" + show_uri(info.uri) +
                      "\") is not in the upload; materials sampling it cannot use it",
                  at(src.pointer, "uri")});
      continue;
    }
    // T7: only PNG and JPEG (by magic bytes, whatever mimeType says) go on to a decoder.
    const bool png = is_png(src.bytes), jpeg = is_jpeg(src.bytes);
    if (!png && !jpeg) {
      out.warnings.push_back(
          Warning{"image_format_unsupported",
                  "image " + std::to_string(i) +
                      " is neither PNG nor JPEG (by its magic bytes); it will not be sampled",
                  src.pointer});
      src.bytes.clear();
      src.available = false;
    } else if ((png && src.mime_type == "image/jpeg") || (jpeg && src.mime_type == "image/png")) {
      out.warnings.push_back(Warning{"image_mime_mismatch",
                                     "image " + std::to_string(i) + " is declared " +
                                         sanitize_text(src.mime_type, 32) + " but its bytes are " +
                                         (png ? "PNG" : "JPEG"),
                                     src.pointer});
    }
  }
  drop_unavailable_textures(out);
  return out;
}

}  // namespace

void drop_unavailable_textures(Asset& asset) {
  for (Material& m : asset.materials) {
    for (int s = 0; s < kTextureSlotCount; ++s) {
      const auto slot = static_cast<TextureSlot>(s);
      TextureRef& ref = m.texture(slot);
      if (!ref.present()) continue;
      const auto t = static_cast<std::size_t>(ref.texture);
      std::string why;
      if (t >= asset.textures.size()) {
        why = "texture " + std::to_string(t) + " does not exist";
      } else if (const int image = asset.textures[t].image; image < 0) {
        why = "texture " + std::to_string(t) + " (/textures/" + std::to_string(t) +
              ") has no PNG or JPEG source image";
      } else if (static_cast<std::size_t>(image) >= asset.images.size()) {
        why = "texture " + std::to_string(t) + " names image " + std::to_string(image) +
              ", which does not exist";
      } else if (const ImageSource& src = asset.images[static_cast<std::size_t>(image)];
                 !src.available) {
        why = "texture " + std::to_string(t) + " samples image " + std::to_string(image) + " (" +
              src.pointer + "), which is unavailable (see the asset warnings)";
      } else {
        continue;
      }
      const std::string name = texture_slot_name(slot);
      m.warnings.push_back(Warning{"texture_missing",
                                   "material " + std::to_string(m.index) + ": " + name + ": " +
                                       why + "; the slot is rendered without its texture",
                                   slot_pointer(m.index, slot)});
      ref.texture = -1;
    }
  }
}

Upload::Kind sniff_upload_kind(const std::string& bytes) {
  return bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0 ? Upload::Kind::Glb
                                                               : Upload::Kind::GltfJson;
}

int json_depth(const std::string& text, int limit) {
  return json_depth_view(text, limit);
}

namespace {
int json_depth_view(std::string_view text, int limit) {
  if (limit < 0) limit = 0;
  int depth = 0, max_depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // skip the escaped character
      else if (c == '"')
        in_string = false;
      continue;
    }
    switch (c) {
      case '"':
        in_string = true;
        break;
      case '[':
      case '{':
        if (++depth > max_depth) {
          max_depth = depth;
          if (max_depth > limit) return max_depth;  // stop early: limit + 1
        }
        break;
      case ']':
      case '}':
        if (depth > 0) --depth;
        break;
      default:
        break;
    }
  }
  return max_depth;
}
}  // namespace

std::vector<std::string> rendered_extensions() {
  return {std::begin(kLookExtensions), std::end(kLookExtensions)};
}

std::vector<std::string> ignorable_required_extensions() {
  std::vector<std::string> out;
  for (const auto& e : kIgnorableExtensions) out.emplace_back(e.name);
  return out;
}

Expected<Asset> load_gltf(const Upload& upload, const Limits& limits) {
  try {
    return load_impl(upload, limits);
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::LimitExceeded, "out of memory while reading the glTF upload");
  } catch (...) {
    return make_error(ErrorCode::Internal, "unexpected failure while reading the glTF upload");
  }
}

}  // namespace swatchd::api

#undef SWATCHD_TRY
