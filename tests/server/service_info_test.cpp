// SwatchService::info() (GET /v1/info) against the option and limit tables: each key once, every
// word, the configured limits and the size range.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "api/option_table.hpp"
#include "fake_renderer.hpp"
#include "server/swatch_service.hpp"

namespace {

using namespace swatchd;
using nlohmann::json;

std::vector<std::string> words(std::string_view option) {
  const auto& o = api::option(option);
  return {o.choices.begin(), o.choices.end()};
}

TEST(ServiceInfo, ListsEveryWordOfTheTableOnceUnderItsKey) {
  testkit::FakeRenderer renderer;
  server::SwatchService service(renderer, {});
  const std::string text = service.info().dump();
  // One "backgrounds" key, and it is the one with pattern.
  std::size_t count = 0;
  for (auto at = text.find("\"backgrounds\""); at != std::string::npos;
       at = text.find("\"backgrounds\"", at + 1))
    ++count;
  EXPECT_EQ(count, 1u);
  const json j = json::parse(text);
  std::vector<std::string> backgrounds = words("background");
  backgrounds.push_back("#rrggbb");
  EXPECT_EQ(j["backgrounds"], json(backgrounds));
  EXPECT_NE(std::find(j["backgrounds"].begin(), j["backgrounds"].end(), "pattern"),
            j["backgrounds"].end());
  EXPECT_EQ(j["tonemaps"], json(words("tonemap")));
  EXPECT_EQ(j["formats"], json(words("format")));
  EXPECT_EQ(j["layouts"], json(words("layout")));
  EXPECT_EQ(j["models"], json(words("model")));
  EXPECT_EQ(j["quality"]["default"], "preview");
}

TEST(ServiceInfo, LimitsAreTheConfiguredOnesAndTheSizeRange) {
  testkit::FakeRenderer renderer;
  server::ServiceConfig config;
  config.limits.max_materials = 7;
  config.limits.max_body_bytes = 1234;
  server::SwatchService service(renderer, config);
  const json limits = service.info()["limits"];
  for (const auto& l : api::kLimitTable)
    EXPECT_EQ(limits[std::string(l.key)], l.get(config.limits)) << l.key;
  EXPECT_EQ(limits["max_materials"], 7);
  EXPECT_EQ(limits["max_multipart_parts"], api::Limits{}.max_multipart_parts);
  EXPECT_EQ(limits["size"], json({{"min", 16}, {"max", 2048}, {"default", 256}}));
  EXPECT_EQ(limits.size(), std::size(api::kLimitTable) + 1);
}

}  // namespace
