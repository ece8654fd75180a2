// server/problem: problem+json bodies from api::ApiError and for protocol-level answers.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/problem.hpp"

namespace {

using namespace swatchd;

TEST(Problem, CarriesStatusCodeTypeDetailFieldPointer) {
  auto e = api::make_error(api::ErrorCode::InvalidGltf, "roughnessFactor 1.1 is over 1", "",
                           "/materials/0/pbrMetallicRoughness/roughnessFactor");
  auto j = nlohmann::json::parse(server::problem_body(e));
  EXPECT_EQ(j["status"], 422);
  EXPECT_EQ(j["code"], "invalid_gltf");
  EXPECT_EQ(j["type"], "https://swatchd.dev/problems/invalid_gltf");
  EXPECT_EQ(j["title"], "Invalid glTF");
  EXPECT_EQ(j["detail"], "roughnessFactor 1.1 is over 1");
  EXPECT_EQ(j["pointer"], "/materials/0/pbrMetallicRoughness/roughnessFactor");
  EXPECT_FALSE(j.contains("field"));
}

TEST(Problem, StatusComesFromTheOneMapping) {
  for (auto code : {api::ErrorCode::MalformedOption, api::ErrorCode::PayloadTooLarge,
                    api::ErrorCode::Busy, api::ErrorCode::Internal, api::ErrorCode::NotFound}) {
    auto p = server::problem_from_error(api::make_error(code, "x"));
    EXPECT_EQ(p.status, api::http_status(code));
    EXPECT_EQ(p.code, api::code_name(code));
  }
}

TEST(Problem, InvalidUtf8InDetailDoesNotThrow) {
  auto e = api::make_error(api::ErrorCode::InvalidGltf, std::string("name \xff\xfe bad"), "m");
  std::string body;
  EXPECT_NO_THROW(body = server::problem_body(e));
  EXPECT_FALSE(nlohmann::json::parse(body, nullptr, false).is_discarded());
}

TEST(Problem, ProtocolProblemIsAboutBlank) {
  auto j = server::to_json(server::protocol_problem(405, "method_not_allowed", "use POST"));
  EXPECT_EQ(j["type"], "about:blank");
  EXPECT_EQ(j["title"], "Method Not Allowed");
  EXPECT_EQ(j["status"], 405);
}

}  // namespace
