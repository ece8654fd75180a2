// The encodings of a response: each format's media type and file extension, and `format=auto`
// resolved from the request's Accept header (RFC 9110, 12.5.1: q-values, specific ranges over
// wildcards).
#pragma once

#include <string_view>

#include "api/options.hpp"

namespace swatchd::server {

const char* media_type(api::Format format);      // "image/webp"
const char* file_extension(api::Format format);  // ".webp"

// The encoding an Accept header asks for, among png, webp, avif and jpeg (not jpeg when the
// background is transparent: it has no alpha). The highest q wins; at equal q a type named
// outright beats one matched by image/* or */*, then png, webp, avif, jpeg in that order. No
// header, or nothing acceptable: png (RFC 9110 lets a server disregard Accept).
api::Format negotiate_format(std::string_view accept, bool transparent);

// When `params` hold format=auto, replaces it with the word negotiate_format picks for `accept`
// and returns true (the response then carries Vary: Accept).
bool resolve_auto_format(api::Params& params, std::string_view accept);

}  // namespace swatchd::server
