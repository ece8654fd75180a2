#include "server/query.hpp"

#include <optional>
#include <string>

namespace swatchd::server {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Form-style decoding: "%XX" -> byte, '+' -> ' '. nullopt on a broken escape.
std::optional<std::string> decode_component(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '+') {
      out.push_back(' ');
    } else if (c == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      int hi = hex_value(s[i + 1]), lo = hex_value(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

api::Expected<api::Params> parse_query(std::string_view target) {
  api::Params params;
  auto q = target.find('?');
  if (q == std::string_view::npos) return params;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    auto amp = query.find('&');
    std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (pair.empty()) continue;
    auto eq = pair.find('=');
    std::string_view raw_name = pair.substr(0, eq);
    std::string_view raw_value =
        eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    auto name = decode_component(raw_name);
    if (!name) {
      return api::make_error(api::ErrorCode::MalformedOption,
                             "a query parameter name holds a broken percent escape "
                             "(% must be followed by two hex digits)");
    }
    auto value = decode_component(raw_value);
    if (!value) {
      return api::make_error(api::ErrorCode::MalformedOption,
                             "query parameter \"" + *name +
                                 "\" holds a broken percent escape (% must be followed by two "
                                 "hex digits)",
                             *name);
    }
    params.emplace_back(std::move(*name), std::move(*value));
  }
  return params;
}

}  // namespace swatchd::server
