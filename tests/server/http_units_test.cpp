// The HTTP helpers alone: query parsing, media types, multipart collection, problem+json, gate.
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/http_server.hpp"
#include "server/multipart.hpp"
#include "server/problem.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

// ---- parse_query -----------------------------------------------------------------------------

TEST(QueryParams, KeepsOrderAndRepeatedNames) {
  auto p = server::parse_query("/v1/swatches?size=64&ior=1.5&material=red&ior=2");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"size", "64"}, {"ior", "1.5"}, {"material", "red"}, {"ior", "2"}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, DecodesPercentAndPlus) {
  auto p = server::parse_query("/x?material=Red%20Car+Paint&background=%23ff0000");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"material", "Red Car Paint"}, {"background", "#ff0000"}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, NameWithoutValueAndEmptyPairs) {
  auto p = server::parse_query("/x?strict&&size=");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"strict", ""}, {"size", ""}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, NoQueryIsEmpty) {
  auto p = server::parse_query("/v1/swatches");
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->empty());
}

TEST(QueryParams, BrokenEscapeIsMalformedOptionNamingTheParameter) {
  for (const char* target : {"/x?ior=1%", "/x?ior=1%2", "/x?ior=%g0"}) {
    auto p = server::parse_query(target);
    ASSERT_FALSE(p.ok()) << target;
    EXPECT_EQ(p.error().code, api::ErrorCode::MalformedOption);
    EXPECT_EQ(p.error().field, "ior") << target;
  }
}

TEST(QueryParams, DecodedCrlfStaysInTheValue) {
  auto p = server::parse_query("/x?material=a%0D%0AX-Injected:%20yes");
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), 1u);
  EXPECT_EQ((*p)[0].second, "a\r\nX-Injected: yes");  // the service validates it, no header sees it
}

// ---- media types -----------------------------------------------------------------------------

TEST(MediaType, LowercasesAndDropsParameters) {
  EXPECT_EQ(server::media_type("Model/GLTF+JSON; charset=utf-8"), "model/gltf+json");
  EXPECT_EQ(server::media_type("  model/gltf-binary  "), "model/gltf-binary");
  EXPECT_EQ(server::media_type(""), "");
}

TEST(MultipartBoundary, AcceptsPlainAndQuoted) {
  auto a = server::multipart_boundary("multipart/form-data; boundary=abc123");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, "abc123");
  auto b = server::multipart_boundary("multipart/form-data; charset=x; Boundary=\"a b'c\"");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, "a b'c");
}

TEST(MultipartBoundary, RefusesMissingEmptyOverlongAndBadCharacters) {
  for (std::string ct :
       {std::string("multipart/form-data"), std::string("multipart/form-data; boundary="),
        std::string("multipart/form-data; boundary=") + std::string(71, 'x'),
        std::string("multipart/form-data; boundary=a\x01z"),
        std::string("multipart/form-data; boundary=\"ab \"")}) {
    auto r = server::multipart_boundary(ct);
    EXPECT_FALSE(r.ok()) << ct;
    if (!r.ok()) {
      EXPECT_EQ(r.error().code, api::ErrorCode::MalformedUpload);
    }
  }
  EXPECT_TRUE(
      server::multipart_boundary("multipart/form-data; boundary=" + std::string(70, 'x')).ok());
}

// ---- MultipartCollector ----------------------------------------------------------------------

TEST(MultipartCollector, BuildsUploadFromParts) {
  api::Limits limits;
  server::MultipartCollector c(limits);
  ASSERT_TRUE(c.on_part("gltf", "scene.gltf"));
  ASSERT_TRUE(c.on_data("{\"asset\":", 9));
  ASSERT_TRUE(c.on_data("{}}", 3));
  ASSERT_TRUE(c.on_part("texture", "textures/a.png"));
  ASSERT_TRUE(c.on_data("PNG", 3));
  ASSERT_TRUE(c.on_part("environment", "sky.hdr"));
  ASSERT_TRUE(c.on_data("#?RADIANCE", 10));
  auto r = c.finish();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->upload.kind, api::Upload::Kind::GltfJson);
  EXPECT_EQ(r->upload.document, "{\"asset\":{}}");
  ASSERT_EQ(r->upload.resources.count("textures/a.png"), 1u);
  EXPECT_EQ(r->upload.resources.at("textures/a.png"), "PNG");
  ASSERT_TRUE(r->environment_bytes.has_value());
  EXPECT_EQ(*r->environment_bytes, "#?RADIANCE");
}

TEST(MultipartCollector, SniffsGlb) {
  api::Limits limits;
  server::MultipartCollector c(limits);
  ASSERT_TRUE(c.on_part("gltf", "x.bin"));
  const std::string glb("glTF\x02\x00\x00\x00\x0c\x00\x00\x00", 12);
  ASSERT_TRUE(c.on_data(glb.data(), glb.size()));
  auto r = c.finish();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->upload.kind, api::Upload::Kind::Glb);
}

TEST(MultipartCollector, RefusesPartsOverTheLimit) {
  api::Limits limits;
  limits.max_multipart_parts = 2;
  server::MultipartCollector c(limits);
  EXPECT_TRUE(c.on_part("gltf", ""));
  EXPECT_TRUE(c.on_part("a", "a.bin"));
  EXPECT_FALSE(c.on_part("b", "b.bin"));
  ASSERT_TRUE(c.error().has_value());
  EXPECT_EQ(c.error()->code, api::ErrorCode::LimitExceeded);
  EXPECT_FALSE(c.finish().ok());
}

TEST(MultipartCollector, RefusesDuplicatesAndNamelessResources) {
  api::Limits limits;
  {
    server::MultipartCollector c(limits);
    EXPECT_TRUE(c.on_part("gltf", ""));
    EXPECT_FALSE(c.on_part("gltf", ""));
    EXPECT_EQ(c.error()->code, api::ErrorCode::MalformedUpload);
  }
  {
    server::MultipartCollector c(limits);
    EXPECT_TRUE(c.on_part("a", "same.png"));
    EXPECT_FALSE(c.on_part("b", "same.png"));
  }
  {
    server::MultipartCollector c(limits);
    EXPECT_FALSE(c.on_part("texture", ""));
    EXPECT_EQ(c.error()->field, "texture");
  }
  {
    server::MultipartCollector c(limits);
    EXPECT_TRUE(c.on_part("environment", "a.hdr"));
    EXPECT_FALSE(c.on_part("environment", "b.hdr"));
  }
}

TEST(MultipartCollector, RefusesEnvironmentOverTheLimitWhileReading) {
  api::Limits limits;
  limits.max_environment_bytes = 8;
  server::MultipartCollector c(limits);
  ASSERT_TRUE(c.on_part("environment", "a.hdr"));
  EXPECT_TRUE(c.on_data("12345678", 8));
  EXPECT_FALSE(c.on_data("9", 1));
  EXPECT_EQ(c.error()->code, api::ErrorCode::LimitExceeded);
  EXPECT_EQ(c.error()->field, "environment");
}

TEST(MultipartCollector, MissingGltfPartIsMalformedUpload) {
  api::Limits limits;
  server::MultipartCollector c(limits);
  ASSERT_TRUE(c.on_part("a", "a.png"));
  auto r = c.finish();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::MalformedUpload);
  EXPECT_EQ(r.error().field, "gltf");
}

// ---- problem+json ----------------------------------------------------------------------------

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

// ---- RenderGate ------------------------------------------------------------------------------

TEST(RenderGate, AdmitsUpToMaxThenRefusesWithoutQueue) {
  server::RenderGate gate(1, 0, 1s);
  auto a = gate.acquire();
  EXPECT_TRUE(static_cast<bool>(a));
  auto b = gate.acquire();
  EXPECT_FALSE(b);
  a.release();
  auto c = gate.acquire();
  EXPECT_TRUE(static_cast<bool>(c));
}

TEST(RenderGate, QueuedWaiterGetsTheFreedSlot) {
  server::RenderGate gate(1, 1, 5s);
  auto a = gate.acquire();
  bool got = false;
  std::thread t([&] { got = static_cast<bool>(gate.acquire()); });
  while (gate.waiting() < 1) std::this_thread::sleep_for(1ms);
  EXPECT_FALSE(gate.acquire());  // queue full
  a.release();
  t.join();
  EXPECT_TRUE(got);
  EXPECT_EQ(gate.active(), 0);
}

TEST(RenderGate, QueuedWaiterGivesUpAfterMaxWait) {
  server::RenderGate gate(1, 1, 50ms);
  auto a = gate.acquire();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(gate.acquire());
  EXPECT_GE(std::chrono::steady_clock::now() - start, 40ms);
  EXPECT_EQ(gate.waiting(), 0);
}

}  // namespace
