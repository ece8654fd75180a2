// Base64 (RFC 4648, standard alphabet): the one codec for data: uris, the JSON manifest and tests.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace swatchd::api {

std::string base64_encode(std::string_view bytes);
// Strict: only the standard alphabet, '=' padding only at the end; nullopt on anything else.
std::optional<std::string> base64_decode(std::string_view text);

}  // namespace swatchd::api
