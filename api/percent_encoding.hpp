// Percent-decoding (RFC 3986 section 2.1): the one decoder for upload uris, query strings and the
// CLI's resource names. Strict: a '%' must be followed by two hex digits, else nothing is decoded.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace swatchd::api {

// What a '+' stands for. In a uri path it is itself; in a query string
// (application/x-www-form-urlencoded) it is a space.
enum class PlusMeans { Plus, Space };

// "%XX" (either case) -> that byte; '+' as `plus` says; every other byte is copied. nullopt when
// a '%' is not followed by two hex digits ("%", "%4", "%G0"). Decoded bytes are not checked
// (%00, %2F and non-UTF-8 come through): callers judge what they may hold.
std::optional<std::string> percent_decode(std::string_view text, PlusMeans plus = PlusMeans::Plus);

}  // namespace swatchd::api
