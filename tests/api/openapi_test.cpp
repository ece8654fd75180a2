// api/openapi.yaml is the contract: every query parameter the parser accepts is documented there
// (and nothing the parser would reject is), and the documented enums match what parses.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "api/options.hpp"
#include "tests/support/test_env.hpp"

namespace swatchd::test {
namespace {

std::string openapi() {
  return read_file(std::string(SWATCHD_SOURCE_DIR) + "/api/openapi.yaml");
}

// The names of the query parameters of POST /v1/swatches ("- name: x" followed by "in: query").
std::set<std::string> documented_query_parameters(const std::string& yaml) {
  std::set<std::string> out;
  const std::regex rule(R"(- name: ([a-z_]+)\s*\n\s*in: query)");
  for (std::sregex_iterator it(yaml.begin(), yaml.end(), rule), end; it != end; ++it)
    out.insert((*it)[1]);
  return out;
}

TEST(OpenApi, DocumentsExactlyTheQueryParametersTheParserAccepts) {
  const std::string yaml = openapi();
  ASSERT_FALSE(yaml.empty());
  const auto documented = documented_query_parameters(yaml);
  const std::set<std::string> accepted(api::option_names().begin(), api::option_names().end());
  for (const auto& name : accepted)
    EXPECT_TRUE(documented.count(name)) << name << " is not in openapi.yaml";
  for (const auto& name : documented)
    EXPECT_TRUE(accepted.count(name)) << name << " is documented but refused";
}

TEST(OpenApi, EveryDocumentedBackgroundParses) {
  for (const char* b : {"checker", "pattern", "environment", "transparent"}) {
    auto o = api::parse_options({{"background", b}}, api::Limits{});
    EXPECT_TRUE(o) << b;
    EXPECT_NE(openapi().find(b), std::string::npos) << b;
  }
}

}  // namespace
}  // namespace swatchd::test
