// The query string of a request target as api::Params, the form api::parse_options reads.
#pragma once

#include <string_view>

#include "api/error.hpp"
#include "api/options.hpp"

namespace swatchd::server {

// "/v1/swatches?ior=1.5&ior=2" -> every parameter in order, repeated names kept, percent-decoding
// and '+' as space applied. A broken percent escape is a malformed_option naming the parameter.
api::Expected<api::Params> parse_query(std::string_view target);

}  // namespace swatchd::server
