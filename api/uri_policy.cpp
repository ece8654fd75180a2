#include "api/uri_policy.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>

#include "api/gltf_tinygltf.hpp"
#include "api/percent_encoding.hpp"

namespace swatchd::api::upload {
namespace {

using gltf_detail::sanitize_text;

ApiError unsafe(const std::string& pointer, const std::string& uri, const std::string& rule) {
  return make_error(ErrorCode::UnsafeUri,
                    "uri \"" + show_uri(uri) + "\" at " + pointer + ": " + rule, {}, pointer);
}

bool is_scheme_char(char c, bool first) {
  if (std::isalpha(static_cast<unsigned char>(c))) return true;
  return !first &&
         (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.');
}

bool is_image_media_type(const std::string& mime) {
  return mime.size() > 6 && mime.compare(0, 6, "image/") == 0 &&
         std::all_of(mime.begin() + 6, mime.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '+' || c == '-';
         });
}

// data:<mime>[;param=value]*;base64,<payload> (RFC 2397, base64 form only).
Err check_data_uri(const std::string& uri, const std::string& pointer, bool for_image,
                   UriInfo& out) {
  const auto comma = uri.find(',');
  if (comma == std::string::npos) return unsafe(pointer, uri, "a data: uri needs a ','");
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
    if (!is_image_media_type(mime)) {
      return unsafe(pointer, uri, "an image data: uri needs an image/* media type");
    }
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
Err check_no_scheme_query_or_fragment(const std::string& uri, const std::string& pointer) {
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
  return std::nullopt;
}

Err check_decoded_characters(const std::string& uri, const std::string& decoded,
                             const std::string& pointer) {
  for (const std::string* s : {&uri, &decoded}) {
    if (s->find('\\') != std::string::npos)
      return unsafe(pointer, uri, "backslashes are not allowed");
  }
  for (char c : decoded) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return unsafe(pointer, uri, "control characters are not allowed");
  }
  if (decoded.front() == '/') {
    return unsafe(pointer, uri, "absolute paths are not allowed; the uri must be relative");
  }
  return std::nullopt;
}

// Segments of the decoded path: no "..", no empty ones ("a//b"), no ':' (C:, scheme smuggled
// through %3A). `normalized` is the path without "." segments.
Err check_segments(const std::string& uri, const std::string& decoded, const std::string& pointer,
                   std::string& normalized) {
  normalized.clear();
  std::size_t start = 0;
  while (true) {
    const auto slash = decoded.find('/', start);
    const std::string seg =
        decoded.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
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
  return std::nullopt;
}

Err check_relative_uri(const std::string& uri, const std::string& pointer, UriInfo& out) {
  SWATCHD_TRY(check_no_scheme_query_or_fragment(uri, pointer));
  const auto decoded = percent_decode(uri);
  if (!decoded) return unsafe(pointer, uri, "malformed percent-encoding");
  SWATCHD_TRY(check_decoded_characters(uri, *decoded, pointer));
  std::string normalized;
  SWATCHD_TRY(check_segments(uri, *decoded, pointer, normalized));
  for (const std::string& key : {*decoded, uri, normalized}) {
    if (std::find(out.lookup_keys.begin(), out.lookup_keys.end(), key) == out.lookup_keys.end()) {
      out.lookup_keys.push_back(key);
    }
  }
  return std::nullopt;
}

}  // namespace

std::string show_uri(const std::string& uri) {
  if (lower(std::string_view(uri).substr(0, 5)) == "data:") {
    const auto comma = uri.find(',');
    return sanitize_text(uri.substr(0, comma == std::string::npos ? 40 : comma + 1), 60) + "...";
  }
  return sanitize_text(uri, 80);
}

Err check_uri(const std::string& uri, const std::string& pointer, bool for_image, UriInfo& out) {
  out = UriInfo{};
  if (uri.empty()) return unsafe(pointer, uri, "an empty uri names no resource");
  if (lower(uri.substr(0, 5)) == "data:") return check_data_uri(uri, pointer, for_image, out);
  return check_relative_uri(uri, pointer, out);
}

const std::string* find_resource(const Upload& upload, const UriInfo& info) {
  for (const auto& key : info.lookup_keys) {
    auto it = upload.resources.find(key);
    if (it != upload.resources.end()) return &it->second;
  }
  return nullptr;
}

}  // namespace swatchd::api::upload
