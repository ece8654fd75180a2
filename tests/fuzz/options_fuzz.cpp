// Fuzz target options: a request target's query string through server::parse_query
// (percent-decoding, '+', repeated names) and then api::parse_options (every option's grammar and
// limits), the path a query takes in POST /v1/swatches. The input is what follows
// "/v1/swatches?".
#include <string>

#include "api/options.hpp"
#include "server/query.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swatchd;
  const std::string target = "/v1/swatches?" + fuzz::bytes(data, size);
  auto params = server::parse_query(target);
  if (!params) {
    fuzz::expect_not_internal(params.error(), "parse_query");
    return 0;
  }
  auto options = api::parse_options(*params, api::Limits{});
  if (!options) fuzz::expect_not_internal(options.error(), "parse_options");
  if (options) {  // a parsed result must print: to_string of every enum it holds
    (void)api::to_string(options->tonemap), (void)api::to_string(options->format);
    (void)api::to_string(options->layout), (void)api::to_string(options->model);
    (void)api::to_string(options->background);
  }
  return 0;
}
