// api/openapi.yaml is the contract, api/option_table.hpp the one declaration of the options:
// every query parameter the table has is documented, with the table's words, range and default,
// and nothing the parser would reject is documented.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "api/option_table.hpp"
#include "api/options.hpp"
#include "tests/support/build_paths.hpp"
#include "tests/support/test_env.hpp"

namespace swatchd::test {
namespace {

std::string openapi() {
  return read_file(std::string(swatchd::test::source_dir()) + "/api/openapi.yaml");
}

// The text of each query parameter of POST /v1/swatches, from its "- name: x" (followed by
// "in: query") to the next parameter or the request body.
std::map<std::string, std::string> query_parameters(const std::string& yaml) {
  std::map<std::string, std::string> out;
  const std::regex rule(R"(- name: ([a-z_]+)\s*\n\s*in: query)");
  std::vector<std::pair<std::string, std::size_t>> starts;
  for (std::sregex_iterator it(yaml.begin(), yaml.end(), rule), end; it != end; ++it)
    starts.emplace_back((*it)[1], static_cast<std::size_t>(it->position()));
  const std::size_t body = yaml.find("requestBody:");
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const std::size_t end = i + 1 < starts.size() ? starts[i + 1].second : body;
    out[starts[i].first] = yaml.substr(starts[i].second, end - starts[i].second);
  }
  return out;
}

std::string unquote(std::string s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '"')) s.erase(0, 1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '"')) s.pop_back();
  return s;
}

// The value of `key: value` in a parameter's text ("" when absent).
std::string field(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(key + R"(:\s*("[^"]*"|[^,}\s]+))"))) return "";
  return unquote(m[1]);
}

std::vector<std::string> enum_words(const std::string& text) {
  std::smatch m;
  std::vector<std::string> out;
  if (!std::regex_search(text, m, std::regex(R"(enum:\s*\[([^\]]*)\])"))) return out;
  std::string list = m[1];
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    out.push_back(unquote(list.substr(start, comma - start)));
    start = comma + 1;
  }
  return out;
}

TEST(OpenApi, DocumentsExactlyTheQueryParametersOfTheTable) {
  const auto documented = query_parameters(openapi());
  ASSERT_FALSE(documented.empty());
  for (const api::OptionSpec& o : api::kOptionTable)
    EXPECT_TRUE(documented.count(std::string(o.name))) << o.name << " is not in openapi.yaml";
  for (const auto& [name, text] : documented)
    EXPECT_NE(api::find_option(name), nullptr) << name << " is documented but refused";
}

TEST(OpenApi, EnumsRangesAndDefaultsAreTheTables) {
  const auto documented = query_parameters(openapi());
  for (const api::OptionSpec& o : api::kOptionTable) {
    const auto it = documented.find(std::string(o.name));
    if (it == documented.end()) continue;  // the test above fails
    const std::string& text = it->second;
    SCOPED_TRACE(std::string(o.name));
    EXPECT_EQ(field(text, "default"), std::string(o.default_value));
    if (o.kind == api::OptionKind::Choice) {
      EXPECT_EQ(enum_words(text), std::vector<std::string>(o.choices.begin(), o.choices.end()));
    } else {
      EXPECT_TRUE(enum_words(text).empty());
    }
    if (o.kind == api::OptionKind::Integer || o.kind == api::OptionKind::Number) {
      EXPECT_EQ(field(text, "type"), o.kind == api::OptionKind::Integer ? "integer" : "number");
      EXPECT_EQ(field(text, "minimum"), std::to_string(o.range.min));
      EXPECT_EQ(field(text, "maximum"), std::to_string(o.range.max));
    } else {
      EXPECT_EQ(field(text, "minimum"), "");
    }
  }
}

TEST(OpenApi, EveryDocumentedWordAndBoundParses) {
  for (const auto& [name, text] : query_parameters(openapi())) {
    for (const std::string& word : enum_words(text)) {
      auto o = api::parse_options({{name, word}}, api::Limits{});
      EXPECT_TRUE(o) << name << "=" << word << ": " << (o ? "" : o.error().detail);
    }
    for (const char* bound : {"minimum", "maximum"}) {
      const std::string v = field(text, bound);
      if (v.empty()) continue;
      auto o = api::parse_options({{name, v}}, api::Limits{});
      EXPECT_TRUE(o) << name << "=" << v << ": " << (o ? "" : o.error().detail);
    }
  }
}

}  // namespace
}  // namespace swatchd::test
