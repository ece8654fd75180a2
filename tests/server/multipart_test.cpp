// server/multipart: media types, the boundary check and the collector of parts, without HTTP.
#include <string>

#include <gtest/gtest.h>

#include "server/multipart.hpp"

namespace {

using namespace swatchd;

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

}  // namespace
