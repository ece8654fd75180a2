#include "api/json_read.hpp"

#include <cctype>

#include "api/gltf_tinygltf.hpp"

namespace swatchd::api::upload {
namespace {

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

}  // namespace

std::string at(const std::string& base, std::string_view key) {
  return base + "/" + ptr_token(key);
}
std::string at(const std::string& base, std::size_t index) {
  return base + "/" + std::to_string(index);
}

std::string show(const json& v) {
  std::string text;
  try {
    text = v.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
  } catch (...) {
    text = "?";
  }
  return gltf_detail::sanitize_text(text, 60);
}

std::string bound(double v) {
  return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : show(json(v));
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

ApiError invalid(const std::string& pointer, std::string detail) {
  return make_error(ErrorCode::InvalidGltf, std::move(detail), {}, pointer);
}
ApiError malformed(std::string detail) {
  return make_error(ErrorCode::MalformedUpload, std::move(detail));
}

const json* member(const json& obj, const char* key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

// (nlohmann refuses 1e999 at parse time; the finiteness check also covers anything built in
// memory.)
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

Err as_float_in(const json& v, const std::string& pointer, const std::string& name, double lo,
                double hi, float& out) {
  double d = 0;
  SWATCHD_TRY(as_number(v, pointer, name, d));
  if (d < lo || d > hi) {
    return invalid(pointer,
                   name + " = " + show(v) + " is outside [" + bound(lo) + ", " + bound(hi) + "]");
  }
  if (std::fabs(d) > FLT_MAX) {
    return invalid(pointer, name + " = " + show(v) + " does not fit a float");
  }
  out = static_cast<float>(d);
  return std::nullopt;
}

Err read_factor(const json& obj, const char* key, const std::string& base, double lo, double hi,
                float& out) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  return as_float_in(*v, at(base, key), key, lo, hi, out);
}

Err require_object(const json& v, const std::string& pointer, std::string_view name) {
  if (!v.is_object())
    return invalid(pointer, std::string(name) + " = " + show(v) + " is not an object");
  return std::nullopt;
}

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

int json_depth_of(std::string_view text, int limit) {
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

}  // namespace swatchd::api::upload
