// Internal to the upload reader (api/*_reader.cpp, glb, uri_policy): the glTF JSON read as typed
// values. Each reader checks one field against the schema's rule and, on failure, returns an
// InvalidGltf error whose pointer is the field's RFC 6901 JSON pointer; values are rejected,
// never clamped (docs/upload.md). Also the iterative depth pre-scan run before any parser.
#pragma once

#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/error.hpp"

// Returns the error of `expr` (an Err) from the enclosing function, if there is one.
#define SWATCHD_TRY(expr)      \
  do {                         \
    if (auto err_ = (expr)) {  \
      return std::move(*err_); \
    }                          \
  } while (0)

namespace swatchd::api::upload {

using json = nlohmann::json;
using Err = std::optional<ApiError>;  // nullopt = the field is valid

// JSON pointers: base + "/" + the escaped key (RFC 6901), or + "/" + the index.
std::string at(const std::string& base, std::string_view key);
std::string at(const std::string& base, std::size_t index);

// A JSON value as it may appear in an error detail: compact, printable, short.
std::string show(const json& v);
// A range bound for a detail: "inf" / "-inf" or the number.
std::string bound(double v);
std::string lower(std::string_view s);

ApiError invalid(const std::string& pointer, std::string detail);  // InvalidGltf
ApiError malformed(std::string detail);                            // MalformedUpload

// obj[key], or nullptr when obj is not an object or has no such member.
const json* member(const json& obj, const char* key);

// A JSON number as a finite double.
Err as_number(const json& v, const std::string& pointer, std::string_view name, double& out);
// A non-negative integer <= max. Integral floats (1.0) are accepted, as the validator does.
Err as_uint(const json& v, const std::string& pointer, std::string_view name, std::uint64_t max,
            std::uint64_t& out);
// An index into an array of `count` entries named `what` ("texture").
Err as_index(const json& v, const std::string& pointer, std::string_view name, std::size_t count,
             std::string_view what, int& out);
// A finite double within [lo, hi] that a float can hold; `name` is how the detail names it.
Err as_float_in(const json& v, const std::string& pointer, const std::string& name, double lo,
                double hi, float& out);

// Optional number field in [lo, hi] (hi may be +inf: then it must still fit a float).
Err read_factor(const json& obj, const char* key, const std::string& base, double lo, double hi,
                float& out);

// Optional array field of exactly N numbers, each in [lo, hi] (errors point at the element).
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
    SWATCHD_TRY(as_float_in((*v)[i], at(pointer, i), name, lo, hi, out[i]));
  }
  return std::nullopt;
}

Err require_object(const json& v, const std::string& pointer, std::string_view name);

// Top-level array of objects (or strings), absent = nullptr.
Err top_array(const json& root, const char* key, bool of_strings, const json*& out);
inline std::size_t count_of(const json* arr) {
  return arr == nullptr ? 0 : arr->size();
}

// Nesting depth ([ and { outside strings), iterative, stopping once over `limit` (returns at
// most limit + 1).
int json_depth_of(std::string_view text, int limit);

}  // namespace swatchd::api::upload
