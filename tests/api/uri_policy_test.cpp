// The uri policy (api/uri_policy.hpp, threat T1 of docs/threats.md): only base64 data: uris and
// relative paths inside the upload, looked up among the parts and never on a disk.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

api::Expected<api::Asset> load_with_buffer_uri(const std::string& uri) {
  GltfBuilder b;
  b.material("m");
  b.raw_buffer({{"uri", uri}, {"byteLength", 16}});
  b.patch("/bufferViews", Json::array({{{"buffer", 0}, {"byteLength", 16}}}));
  b.patch("/images", Json::array({{{"bufferView", 0}, {"mimeType", "image/png"}}}));
  return load(b.upload_gltf());
}

api::Expected<api::Asset> load_with_image_uri(const std::string& uri) {
  GltfBuilder b;
  b.material("m").base_color_texture(b.texture(b.image_external(uri, std::nullopt)));
  return load(b.upload_gltf());
}

// The uri is refused both as a buffer's and as an image's, and `secret` is not in the detail.
void expect_unsafe(const std::string& uri, const std::string& secret = {}) {
  SCOPED_TRACE("uri " + uri);
  auto rb = load_with_buffer_uri(uri);
  EXPECT_ERROR(rb, ErrorCode::UnsafeUri);
  EXPECT_EQ(rb.error().pointer, "/buffers/0/uri");
  auto ri = load_with_image_uri(uri);
  EXPECT_ERROR(ri, ErrorCode::UnsafeUri);
  EXPECT_EQ(ri.error().pointer, "/images/0/uri");
  if (!secret.empty()) {
    EXPECT_EQ(rb.error().detail.find(secret), std::string::npos);
    EXPECT_EQ(ri.error().detail.find(secret), std::string::npos);
  }
}

// ---- accepted uris
// --------------------------------------------------------------------------------

TEST(UriPolicy, ResolvesPercentEncodedRelativeUriAgainstTheDecodedPartName) {
  const std::string png = test::make_png(2, 2);
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_external("my%20tex.png", std::nullopt)));
  auto up = b.upload_gltf();
  up.resources["my tex.png"] = png;
  auto r = load(up);
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images[0].available);
  EXPECT_EQ(r->images[0].bytes, png);
}

TEST(UriPolicy, AcceptsSubfolderUris) {
  const std::string png = test::make_png(2, 2);
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_external("textures/a.png", png)));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images[0].available);
}

TEST(UriPolicy, RelativeUriIsServedOnlyFromTheUploadNeverFromTheWorkingDirectory) {
  // A file that exists relative to the working directory must not be read.
  const std::string name = "swatchd_gltf_cwd_secret.png";
  const std::string png = test::make_png(2, 2);
  { std::ofstream(name, std::ios::binary) << png; }
  auto r = load_with_image_uri(name);
  std::error_code ec;
  std::filesystem::remove(name, ec);
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);
  EXPECT_TRUE(r->images[0].bytes.empty());
  const auto* w = find_warning(r->warnings, "image_missing");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/images/0/uri");
}

// ---- refused uris
// ---------------------------------------------------------------------------------

TEST(UriPolicy, RejectsAbsoluteUriAndNeverReadsTheFile) {
  TempFile secret("swatchd_gltf_secret_abs.bin", "TOP-SECRET-CONTENT-1234567890AB");
  ASSERT_TRUE(std::filesystem::exists(secret.path));
  expect_unsafe(secret.path.string(), secret.content);
  expect_unsafe("/etc/passwd", "root:");
}

TEST(UriPolicy, RejectsUriWithDotDotSegment) {
  expect_unsafe("../secret");
  expect_unsafe("a/../../secret");
  expect_unsafe("a/..");
}

TEST(UriPolicy, RejectsPercentEncodedDotDotSegment) {
  expect_unsafe("%2e%2e%2fsecret");
  expect_unsafe("%2E%2E/secret");
  expect_unsafe("a/%2e%2e/%2e%2e/etc/passwd");
  expect_unsafe("%2fetc%2fpasswd");  // decodes to an absolute path
}

TEST(UriPolicy, RejectsFileAndHttpSchemes) {
  expect_unsafe("file:///etc/passwd", "root:");
  expect_unsafe("http://x");
  expect_unsafe("https://example.com/a.bin");
  expect_unsafe("FILE:/etc/passwd");
  expect_unsafe("C:/Windows/win.ini");
  expect_unsafe("C%3A/Windows/win.ini");
}

TEST(UriPolicy, RejectsBackslashesControlCharactersAndMalformedEscapes) {
  expect_unsafe("..\\secret");
  expect_unsafe("a\\b.png");
  expect_unsafe("a%5cb.png");
  expect_unsafe("a%00.png");
  expect_unsafe("a%zz.png");
  expect_unsafe("a%2");
  expect_unsafe("//host/share");
  expect_unsafe("a.png?x=1");
  expect_unsafe("");
}

TEST(UriPolicy, RejectsNonBase64DataUrisAndOddMediaTypes) {
  auto r = load_with_buffer_uri("data:application/octet-stream,abc");
  EXPECT_ERROR(r, ErrorCode::UnsafeUri);
  auto r1 = load_with_buffer_uri("data:text/html;base64,AAAA");
  EXPECT_ERROR(r1, ErrorCode::UnsafeUri);
  auto r2 = load_with_image_uri("data:application/x-sh;base64,AAAA");
  EXPECT_ERROR(r2, ErrorCode::UnsafeUri);
}

TEST(UriPolicy, RejectsInvalidBase64InADataUri) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_data_uri("x")));
  b.patch("/images/0/uri", "data:image/png;base64,!!!!");
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/images/0/uri");
}

TEST(UriPolicy, RejectsUnsafeUriEvenOnABufferOnlyMeshesUse) {
  GltfBuilder b;
  b.material("m");
  b.mesh_with_external_buffer("/etc/passwd", 36);
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::UnsafeUri);
  EXPECT_EQ(r.error().pointer, "/buffers/0/uri");
}

}  // namespace
