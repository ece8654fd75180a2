#include "server/query.hpp"

#include <string>

#include "api/percent_encoding.hpp"

namespace swatchd::server {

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
    auto name = api::percent_decode(raw_name, api::PlusMeans::Space);
    if (!name) {
      return api::make_error(api::ErrorCode::MalformedOption,
                             "a query parameter name holds a broken percent escape "
                             "(% must be followed by two hex digits)");
    }
    auto value = api::percent_decode(raw_value, api::PlusMeans::Space);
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
