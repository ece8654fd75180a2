// load_gltf on generated fixtures: input kinds, the threats T1-T7 of
// shared/research/reliability.md as regression tests, material validation and defaults.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_tinygltf.hpp"
#include "api/gltf_upload.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using api::ErrorCode;
using api::TextureSlot;
using test::GltfBuilder;
using test::Json;

api::Limits limits() {
  return api::Limits{};
}

api::Expected<api::Asset> load(const api::Upload& up) {
  return api::load_gltf(up, limits());
}

api::Upload gltf_text(std::string text) {
  api::Upload up;
  up.kind = api::Upload::Kind::GltfJson;
  up.document = std::move(text);
  return up;
}

api::Upload glb_bytes(std::string bytes) {
  api::Upload up;
  up.kind = api::Upload::Kind::Glb;
  up.document = std::move(bytes);
  return up;
}

bool has_warning(const api::Warnings& warnings, const std::string& code) {
  for (const auto& w : warnings) {
    if (w.code == code) return true;
  }
  return false;
}

const api::Warning* find_warning(const api::Warnings& warnings, const std::string& code) {
  for (const auto& w : warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

#define EXPECT_ERROR(result, expected_code)                                          \
  do {                                                                               \
    ASSERT_FALSE((result).ok()) << "expected " << api::code_name(expected_code);     \
    EXPECT_EQ((result).error().code, (expected_code))                                \
        << api::code_name((result).error().code) << ": " << (result).error().detail; \
  } while (0)

// A temp file with known content, removed at scope exit.
struct TempFile {
  std::filesystem::path path;
  std::string content;
  explicit TempFile(const std::string& name, std::string text) : content(std::move(text)) {
    path = std::filesystem::temp_directory_path() / name;
    std::ofstream(path, std::ios::binary) << content;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

// ---- input kinds -----------------------------------------------------------------------------

TEST(GltfUpload, SniffsGlbMagicElseJson) {
  EXPECT_EQ(api::sniff_upload_kind("glTF\x02\0\0\0"), api::Upload::Kind::Glb);
  EXPECT_EQ(api::sniff_upload_kind("{\"asset\":{}}"), api::Upload::Kind::GltfJson);
  EXPECT_EQ(api::sniff_upload_kind("glT"), api::Upload::Kind::GltfJson);
  EXPECT_EQ(api::sniff_upload_kind(""), api::Upload::Kind::GltfJson);
}

TEST(GltfUpload, LoadsTheSameMaterialsAndImageFromGlbDataUriAndMultipart) {
  const std::string png = test::make_png(2, 2, 10, 20, 30, 255);
  GltfBuilder embedded;
  embedded.material("red").base_color(1, 0, 0, 1).ior(1.33);
  embedded.material("tex").base_color_texture(embedded.texture(embedded.image_embedded(png)));

  GltfBuilder external;
  external.material("red").base_color(1, 0, 0, 1).ior(1.33);
  external.material("tex").base_color_texture(
      external.texture(external.image_external("tex.png", png)));

  GltfBuilder data;
  data.material("red").base_color(1, 0, 0, 1).ior(1.33);
  data.material("tex").base_color_texture(data.texture(data.image_data_uri(png)));

  for (const auto& up : {embedded.upload_glb(), embedded.upload_gltf(), external.upload_gltf(),
                         external.upload_glb(), data.upload_gltf(), data.upload_glb()}) {
    auto r = load(up);
    ASSERT_TRUE(r.ok()) << r.error().detail;
    ASSERT_EQ(r->materials.size(), 2u);
    EXPECT_EQ(r->materials[0].name, "red");
    EXPECT_EQ(r->materials[0].base_color, (std::array<float, 4>{1, 0, 0, 1}));
    EXPECT_DOUBLE_EQ(r->materials[0].ior, 1.33);
    EXPECT_EQ(r->materials[1].texture(TextureSlot::BaseColor).texture, 0);
    ASSERT_EQ(r->textures.size(), 1u);
    EXPECT_EQ(r->textures[0].image, 0);
    ASSERT_EQ(r->images.size(), 1u);
    EXPECT_TRUE(r->images[0].available);
    EXPECT_EQ(r->images[0].bytes, png);
    EXPECT_EQ(r->images[0].mime_type, "image/png");
    EXPECT_EQ(r->images[0].pointer, "/images/0");
    EXPECT_TRUE(r->warnings.empty()) << r->warnings[0].code;
  }
}

TEST(GltfUpload, ResolvesPercentEncodedRelativeUriAgainstTheDecodedPartName) {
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

TEST(GltfUpload, AcceptsSubfolderUris) {
  const std::string png = test::make_png(2, 2);
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_external("textures/a.png", png)));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images[0].available);
}

TEST(GltfUpload, RejectsEmptyAndNonJsonUploads) {
  EXPECT_ERROR(load(gltf_text("")), ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(gltf_text("not json")), ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(gltf_text("[1,2]")), ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(gltf_text("{\"asset\":{\"version\":\"2.0\"}, \"x\": 1e999}")),
               ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(gltf_text("\xEF\xBB\xBF{\"asset\":{\"version\":\"2.0\"}}")),
               ErrorCode::MalformedUpload);
}

TEST(GltfUpload, RejectsMissingAssetVersion) {
  auto r = load(gltf_text(R"({"materials":[]})"));
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/asset");
  auto r1 = load(gltf_text(R"({"asset":{"version":"1.0"}})"));
  EXPECT_ERROR(r1, ErrorCode::InvalidGltf);
  EXPECT_EQ(r1.error().pointer, "/asset/version");
}

TEST(GltfUpload, LoadsADocumentWithoutMaterials) {
  auto r = load(gltf_text(R"({"asset":{"version":"2.0"}})"));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->materials.empty());
}

// ---- T1: uris never reach the disk -----------------------------------------------------------

struct UriCase {
  std::string uri;
};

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

TEST(GltfUpload, RejectsAbsoluteUriAndNeverReadsTheFile) {
  TempFile secret("swatchd_gltf_secret_abs.bin", "TOP-SECRET-CONTENT-1234567890AB");
  ASSERT_TRUE(std::filesystem::exists(secret.path));
  expect_unsafe(secret.path.string(), secret.content);
  expect_unsafe("/etc/passwd", "root:");
}

TEST(GltfUpload, RejectsUriWithDotDotSegment) {
  expect_unsafe("../secret");
  expect_unsafe("a/../../secret");
  expect_unsafe("a/..");
}

TEST(GltfUpload, RejectsPercentEncodedDotDotSegment) {
  expect_unsafe("%2e%2e%2fsecret");
  expect_unsafe("%2E%2E/secret");
  expect_unsafe("a/%2e%2e/%2e%2e/etc/passwd");
  expect_unsafe("%2fetc%2fpasswd");  // decodes to an absolute path
}

TEST(GltfUpload, RejectsFileAndHttpSchemes) {
  expect_unsafe("file:///etc/passwd", "root:");
  expect_unsafe("http://x");
  expect_unsafe("https://example.com/a.bin");
  expect_unsafe("FILE:/etc/passwd");
  expect_unsafe("C:/Windows/win.ini");
  expect_unsafe("C%3A/Windows/win.ini");
}

TEST(GltfUpload, RejectsBackslashesControlCharactersAndMalformedEscapes) {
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

TEST(GltfUpload, RejectsNonBase64DataUrisAndOddMediaTypes) {
  auto r = load_with_buffer_uri("data:application/octet-stream,abc");
  EXPECT_ERROR(r, ErrorCode::UnsafeUri);
  auto r1 = load_with_buffer_uri("data:text/html;base64,AAAA");
  EXPECT_ERROR(r1, ErrorCode::UnsafeUri);
  auto r2 = load_with_image_uri("data:application/x-sh;base64,AAAA");
  EXPECT_ERROR(r2, ErrorCode::UnsafeUri);
}

TEST(GltfUpload, RejectsInvalidBase64InADataUri) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_data_uri("x")));
  b.patch("/images/0/uri", "data:image/png;base64,!!!!");
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/images/0/uri");
}

TEST(GltfUpload, RejectsUnsafeUriEvenOnABufferOnlyMeshesUse) {
  GltfBuilder b;
  b.material("m");
  b.mesh_with_external_buffer("/etc/passwd", 36);
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::UnsafeUri);
  EXPECT_EQ(r.error().pointer, "/buffers/0/uri");
}

TEST(GltfUpload, RelativeUriIsServedOnlyFromTheUploadNeverFromTheWorkingDirectory) {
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

// ---- T2: JSON depth --------------------------------------------------------------------------

// A glTF whose total nesting depth is exactly `depth` (root object = 1, materials array = 2,
// material object = 3, extras arrays from 4 on).
std::string gltf_with_depth(int depth) {
  std::string extras;
  for (int i = 3; i < depth; ++i) extras += '[';
  for (int i = 3; i < depth; ++i) extras += ']';
  if (extras.empty()) extras = "0";
  return R"({"asset":{"version":"2.0"},"materials":[{"name":"deep","extras":)" + extras + "}]}";
}

TEST(GltfUpload, JsonDepthCountsBracketsOutsideStrings) {
  EXPECT_EQ(api::json_depth("", 64), 0);
  EXPECT_EQ(api::json_depth("{}", 64), 1);
  EXPECT_EQ(api::json_depth(R"({"a":[{"b":[]}]})", 64), 4);
  EXPECT_EQ(api::json_depth(R"({"a":"[[[[{{{{"})", 64), 1);
  EXPECT_EQ(api::json_depth(R"({"a":"\"[[[[","b":[1]})", 64), 2);
  EXPECT_EQ(api::json_depth(R"(["\\",[[]]])", 64), 3);
  EXPECT_EQ(api::json_depth(std::string(100, '['), 10), 11);  // stops at limit + 1
}

TEST(GltfUpload, AcceptsJsonDepth64) {
  EXPECT_EQ(api::json_depth(gltf_with_depth(64), 64), 64);
  auto r = load(gltf_text(gltf_with_depth(64)));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.at(0).name, "deep");
}

TEST(GltfUpload, RejectsJsonDepth65NamingTheLimit) {
  auto r = load(gltf_text(gltf_with_depth(65)));
  EXPECT_ERROR(r, ErrorCode::LimitExceeded);
  EXPECT_NE(r.error().detail.find("max_json_depth"), std::string::npos) << r.error().detail;
}

TEST(GltfUpload, RejectsDeepNestingOf10kAnd1MWithoutCrashing) {
  for (int n : {10'000, 1'000'000}) {
    auto r = load(gltf_text(gltf_with_depth(n)));
    EXPECT_ERROR(r, ErrorCode::LimitExceeded);
    auto raw = load(gltf_text(std::string(static_cast<std::size_t>(n), '[')));
    EXPECT_ERROR(raw, ErrorCode::LimitExceeded);
    auto glb = load(glb_bytes(test::make_glb(std::string(static_cast<std::size_t>(n), '['))));
    EXPECT_ERROR(glb, ErrorCode::LimitExceeded);
  }
}

TEST(GltfUpload, HonoursAConfiguredDepthLimit) {
  api::Limits l;
  l.max_json_depth = 8;
  EXPECT_TRUE(api::load_gltf(gltf_text(gltf_with_depth(8)), l).ok());
  EXPECT_FALSE(api::load_gltf(gltf_text(gltf_with_depth(9)), l).ok());
}

// ---- T3: GLB container -----------------------------------------------------------------------

std::string minimal_json() {
  return R"({"asset":{"version":"2.0"},"materials":[{"name":"a"}]})";
}

std::string padded(std::string s, char pad = ' ') {
  while (s.size() % 4 != 0) s += pad;
  return s;
}

TEST(GltfUpload, LoadsAMinimalGlb) {
  auto r = load(glb_bytes(test::make_glb(minimal_json())));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.at(0).name, "a");
}

TEST(GltfUpload, RejectsTruncatedGlbHeader) {
  const std::string glb = test::make_glb(minimal_json());
  for (std::size_t n : {0u, 4u, 7u, 11u}) {
    auto r = load(glb_bytes(glb.substr(0, n)));
    EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  }
}

TEST(GltfUpload, RejectsGlbWithBadMagic) {
  std::string glb = test::make_glb(minimal_json());
  glb[0] = 'x';
  auto r = load(glb_bytes(glb));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("magic"), std::string::npos);
}

TEST(GltfUpload, RejectsGlbWithBadVersion) {
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, padded(minimal_json())}}, 1)));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("version"), std::string::npos);
}

TEST(GltfUpload, RejectsGlbLengthMismatch) {
  const auto chunks = std::vector<test::GlbChunk>{{test::kChunkJson, padded(minimal_json())}};
  const std::string good = test::make_glb_raw(chunks);
  for (std::uint32_t total : {static_cast<std::uint32_t>(good.size() - 4),
                              static_cast<std::uint32_t>(good.size() + 4), 0u, 0xFFFFFFFFu}) {
    auto r = load(glb_bytes(test::make_glb_raw(chunks, 2, total)));
    EXPECT_ERROR(r, ErrorCode::MalformedUpload);
    EXPECT_NE(r.error().detail.find("length"), std::string::npos);
  }
  // Trailing bytes after a correct header length are a mismatch too.
  auto r = load(glb_bytes(good + std::string(4, '\0')));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
}

TEST(GltfUpload, RejectsBinChunkLengthPastEndByItsHeaderSize) {
  // T3: tinygltf 2.7.0 forgets the 8-byte chunk header when checking the BIN length.
  const std::string json = padded(minimal_json());
  const std::string bin(16, '\x7f');
  const auto len = static_cast<std::uint32_t>(bin.size() + 8);  // claims its header as data
  auto r =
      load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}, {test::kChunkBin, bin, len}})));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("past the end"), std::string::npos) << r.error().detail;
  // And a JSON chunk whose length runs past the end; and a huge one (no overflow).
  for (std::uint32_t l : {static_cast<std::uint32_t>(json.size() + 4), 0xFFFFFFF0u, 0xFFFFFFFFu}) {
    auto rj = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json, l}})));
    EXPECT_ERROR(rj, ErrorCode::MalformedUpload);
  }
}

TEST(GltfUpload, RejectsMisalignedGlbChunk) {
  std::string json = minimal_json();
  while (json.size() % 4 != 2) json += ' ';  // length not a multiple of 4
  ASSERT_NE(json.size() % 4, 0u);
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}})));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("multiple of 4"), std::string::npos) << r.error().detail;
}

TEST(GltfUpload, RejectsGlbWithoutJsonChunk) {
  auto header_only = load(glb_bytes(test::make_glb_raw({})));
  EXPECT_ERROR(header_only, ErrorCode::MalformedUpload);
  EXPECT_NE(header_only.error().detail.find("JSON"), std::string::npos);
  auto bin_first = load(glb_bytes(test::make_glb_raw({{test::kChunkBin, std::string(8, '\0')}})));
  EXPECT_ERROR(bin_first, ErrorCode::MalformedUpload);
  auto empty_json = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, ""}})));
  EXPECT_ERROR(empty_json, ErrorCode::MalformedUpload);
  auto truncated_chunk_header = load(glb_bytes(test::make_glb_raw({}) + std::string(4, '\0')));
  EXPECT_ERROR(truncated_chunk_header, ErrorCode::MalformedUpload);
}

TEST(GltfUpload, RejectsDuplicateAndMisplacedGlbChunks) {
  const std::string json = padded(minimal_json());
  const std::string bin(8, '\0');
  EXPECT_ERROR(
      load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}, {test::kChunkJson, json}}))),
      ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(glb_bytes(test::make_glb_raw(
                   {{test::kChunkJson, json}, {test::kChunkBin, bin}, {test::kChunkBin, bin}}))),
               ErrorCode::MalformedUpload);
  EXPECT_ERROR(load(glb_bytes(test::make_glb_raw(
                   {{test::kChunkJson, json}, {0x12345678u, bin}, {test::kChunkBin, bin}}))),
               ErrorCode::MalformedUpload);
}

TEST(GltfUpload, IgnoresUnknownGlbChunksAfterTheBinChunk) {
  const std::string json = padded(minimal_json());
  auto r = load(glb_bytes(test::make_glb_raw(
      {{test::kChunkJson, json}, {test::kChunkBin, std::string(8, '\0')}, {0x12345678u, "abcd"}})));
  ASSERT_TRUE(r.ok()) << r.error().detail;
}

TEST(GltfUpload, RejectsGlbBufferWithoutBinChunkWhenAnImageNeedsIt) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  const std::string json = b.document(true).dump();
  auto r = load(glb_bytes(test::make_glb(json)));  // no BIN chunk
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/buffers/0");
}

TEST(GltfUpload, RejectsBufferByteLengthLargerThanTheBinChunk) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  Json doc = b.document(true);
  const std::size_t real = b.binary().size();
  doc["buffers"][0]["byteLength"] = real + 64;
  doc["bufferViews"][0]["byteLength"] = real + 60;
  auto r = load(glb_bytes(test::make_glb(doc.dump(), b.binary())));
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/buffers/0/byteLength");
}

// ---- T4: image bufferView ranges -------------------------------------------------------------

api::Expected<api::Asset> load_with_view(Json offset, Json length, bool glb) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  if (!offset.is_null()) b.patch("/bufferViews/0/byteOffset", offset);
  if (!length.is_null()) b.patch("/bufferViews/0/byteLength", length);
  return load(glb ? b.upload_glb() : b.upload_gltf());
}

TEST(GltfUpload, RejectsImageBufferViewOffsetsFarPastTheBuffer) {
  for (bool glb : {true, false}) {
    for (Json offset : {Json(1ull << 40), Json(1ull << 31), Json(1ull << 32), Json(UINT64_MAX)}) {
      SCOPED_TRACE(offset.dump());
      auto r = load_with_view(offset, Json(), glb);
      EXPECT_ERROR(r, ErrorCode::InvalidGltf);
      EXPECT_EQ(r.error().pointer, "/bufferViews/0/byteOffset");
    }
  }
}

TEST(GltfUpload, RejectsImageBufferViewLengthPastTheEnd) {
  const std::size_t size = test::make_png(2, 2).size();
  for (bool glb : {true, false}) {
    auto r = load_with_view(Json(), Json(size + 1000), glb);
    EXPECT_ERROR(r, ErrorCode::InvalidGltf);
    EXPECT_EQ(r.error().pointer, "/bufferViews/0/byteLength");
    // offset + length overflowing 64 bits
    auto r2 = load_with_view(Json(4), Json(UINT64_MAX - 2), glb);
    EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
    auto r3 = load_with_view(Json(-4), Json(), glb);
    EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
    auto r4 = load_with_view(Json(), Json(0), glb);
    EXPECT_ERROR(r4, ErrorCode::InvalidGltf);
  }
}

TEST(GltfUpload, AcceptsImageBufferViewEndingExactlyAtTheBufferEnd) {
  GltfBuilder b;
  const std::string png = test::make_png(2, 2);
  b.material().base_color_texture(b.texture(b.image_embedded(png)));
  ASSERT_EQ(b.binary().size(), png.size());
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->images[0].bytes, png);
}

TEST(GltfUpload, RejectsImageWithUnknownBufferViewOrBuffer) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  b.patch("/images/0/bufferView", 7);
  auto r = load(b.upload_glb());
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/images/0/bufferView");

  GltfBuilder c;
  c.material().base_color_texture(c.texture(c.image_embedded(test::make_png(2, 2))));
  c.patch("/bufferViews/0/buffer", 3);
  auto r2 = load(c.upload_glb());
  EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
  EXPECT_EQ(r2.error().pointer, "/bufferViews/0/buffer");
}

// ---- T5: byteLength 0 / -1 and other exception bait ------------------------------------------

TEST(GltfUpload, RejectsBufferByteLengthZeroAndNegative) {
  for (bool glb : {true, false}) {
    for (Json length : {Json(0), Json(-1), Json("16"), Json(1.5)}) {
      SCOPED_TRACE(length.dump());
      GltfBuilder b;
      b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
      b.patch("/buffers/0/byteLength", length);
      auto r = load(glb ? b.upload_glb() : b.upload_gltf());
      EXPECT_ERROR(r, ErrorCode::InvalidGltf);
      EXPECT_EQ(r.error().pointer, "/buffers/0/byteLength");
    }
  }
}

TEST(GltfUpload, AcceptsBufferByteLengthOne) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded("x")));
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);  // "x" is neither PNG nor JPEG
  EXPECT_TRUE(has_warning(r->warnings, "image_format_unsupported"));
}

TEST(GltfUpload, RejectsWrongTypesWithoutThrowing) {
  for (const char* doc : {
           R"({"asset":{"version":"2.0"},"materials":{}})",
           R"({"asset":{"version":"2.0"},"materials":[1]})",
           R"({"asset":{"version":"2.0"},"images":[{"uri":5}]})",
           R"({"asset":{"version":"2.0"},"images":[{}]})",
           R"({"asset":{"version":"2.0"},"images":[{"uri":"a.png","bufferView":0}]})",
           R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":[]}]})",
           R"({"asset":{"version":"2.0"},"textures":[{"source":0}]})",
           R"({"asset":{"version":"2.0"},"textures":[{"source":-1}]})",
           R"({"asset":{"version":"2.0"},"extensionsRequired":[1]})",
           R"({"asset":[]})",
       }) {
    SCOPED_TRACE(doc);
    auto r = load(gltf_text(doc));
    EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  }
}

// ---- T6: no decoding -------------------------------------------------------------------------

TEST(GltfUpload, DoesNotDecodeABombPngHeader) {
  const std::string bomb = test::make_png_claiming(16384, 16384);
  ASSERT_LT(bomb.size(), 10'000u);
  for (int kind = 0; kind < 3; ++kind) {
    GltfBuilder b;
    int image = kind == 0   ? b.image_embedded(bomb)
                : kind == 1 ? b.image_data_uri(bomb)
                            : b.image_external("bomb.png", bomb);
    b.material().base_color_texture(b.texture(image));
    const auto start = std::chrono::steady_clock::now();
    auto r = load(kind == 0 ? b.upload_glb() : b.upload_gltf());
    const auto elapsed = std::chrono::steady_clock::now() - start;
    ASSERT_TRUE(r.ok()) << r.error().detail;
    EXPECT_TRUE(r->images[0].available);
    EXPECT_EQ(r->images[0].bytes, bomb);  // the encoded bytes, nothing decoded
    EXPECT_LT(elapsed, std::chrono::seconds(2));
  }
}

TEST(GltfUpload, ManyImagesAreCopiedNotDecoded) {
  GltfBuilder b;
  const std::string png = test::make_png(2, 2);
  for (int i = 0; i < 100; ++i) b.texture(b.image_embedded(png));
  b.material().base_color_texture(99);
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->images.size(), 100u);
  for (const auto& im : r->images) EXPECT_EQ(im.bytes, png);
}

// ---- T7: magic bytes -------------------------------------------------------------------------

TEST(GltfUpload, AcceptsJpegMagicAndWarnsOnMismatchedMime) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::fake_jpeg(), "image/png")));
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images[0].available);
  EXPECT_TRUE(has_warning(r->warnings, "image_mime_mismatch"));
}

TEST(GltfUpload, MarksNonPngNonJpegImagesUnavailableWithAWarning) {
  GltfBuilder b;
  b.material().base_color_texture(
      b.texture(b.image_external("a.gif", std::string("GIF89a\x01\0\x01\0", 10), "image/gif")));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);
  EXPECT_TRUE(r->images[0].bytes.empty());
  const auto* w = find_warning(r->warnings, "image_format_unsupported");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/images/0");
}

// ---- missing resources -----------------------------------------------------------------------

TEST(GltfUpload, MissingMeshBufferIsAWarningAndMaterialsStillLoad) {
  GltfBuilder b;
  b.material("red").base_color(1, 0, 0, 1);
  b.material("blue").base_color(0, 0, 1, 1);
  b.mesh_with_external_buffer("mesh.bin", 36);  // not in the upload
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.size(), 2u);
  const auto* w = find_warning(r->warnings, "mesh_buffers_not_needed");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/buffers/0/uri");
  EXPECT_NE(w->detail.find("mesh"), std::string::npos);
}

TEST(GltfUpload, PresentMeshBufferIsDroppedSilently) {
  GltfBuilder b;
  b.material("red");
  b.mesh_with_external_buffer("mesh.bin", 36, std::string(36, '\0'));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());
}

TEST(GltfUpload, MissingImageIsUnavailableWithAWarningNotAnError) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_external("missing.png", std::nullopt)));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);
  EXPECT_TRUE(has_warning(r->warnings, "image_missing"));
}

TEST(GltfUpload, MissingImageBufferMakesItsImagesUnavailable) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  b.patch("/buffers/0/uri", "images.bin");  // external, not in the upload
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);
  const auto* w = find_warning(r->warnings, "image_buffer_missing");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/buffers/0/uri");

  // ... and the same buffer as a multipart part works.
  auto up = b.upload_gltf();
  up.resources["images.bin"] = b.binary();
  auto r2 = load(up);
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_TRUE(r2->images[0].available);
  EXPECT_EQ(r2->images[0].bytes, test::make_png(2, 2));
}

// ---- materials: validation (reject, never clamp) ---------------------------------------------

api::Expected<api::Asset> load_material(const std::function<void(test::MaterialBuilder&)>& fn) {
  GltfBuilder b;
  b.material("ok");
  fn(b.material("under test"));
  return load(b.upload_gltf());
}

void expect_invalid_field(const api::Expected<api::Asset>& r, const std::string& pointer,
                          const std::string& field, const std::string& value) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidGltf) << r.error().detail;
  EXPECT_EQ(r.error().pointer, pointer);
  EXPECT_NE(r.error().detail.find(field), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find(value), std::string::npos) << r.error().detail;
}

TEST(GltfUpload, RejectsRoughnessOutsideZeroToOne) {
  expect_invalid_field(load_material([](auto& m) { m.roughness(-0.1); }),
                       "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "-0.1");
  expect_invalid_field(load_material([](auto& m) { m.roughness(1.1); }),
                       "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "1.1");
  expect_invalid_field(load_material([](auto& m) { m.metallic(2); }),
                       "/materials/1/pbrMetallicRoughness/metallicFactor", "metallicFactor", "2");
}

TEST(GltfUpload, RejectsBaseColorWithThreeComponents) {
  auto r = load_material([](auto& m) {
    m.set("/pbrMetallicRoughness/baseColorFactor", {1, 0, 0});
  });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/baseColorFactor", "baseColorFactor",
                       "4");
  auto r2 = load_material([](auto& m) { m.base_color(1, 0, 1.5, 1); });
  expect_invalid_field(r2, "/materials/1/pbrMetallicRoughness/baseColorFactor/2",
                       "baseColorFactor[2]", "1.5");
  auto r3 = load_material([](auto& m) {
    m.set("/pbrMetallicRoughness/baseColorFactor", {1, 0, "0", 1});
  });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

TEST(GltfUpload, RejectsNonNumericFactors) {
  auto r = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", "0.5"); });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "not a number");
  auto r2 = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", true); });
  EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
  auto r3 = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", nullptr); });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

TEST(GltfUpload, RejectsEmissiveOutOfRangeOrWrongArity) {
  expect_invalid_field(load_material([](auto& m) { m.emissive(0, 2, 0); }),
                       "/materials/1/emissiveFactor/1", "emissiveFactor[1]", "2");
  auto r = load_material([](auto& m) { m.set("/emissiveFactor", {1, 1, 1, 1}); });
  expect_invalid_field(r, "/materials/1/emissiveFactor", "emissiveFactor", "3");
  expect_invalid_field(load_material([](auto& m) { m.emissive_strength(-1); }),
                       "/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength",
                       "emissiveStrength", "-1");
}

TEST(GltfUpload, RejectsIorBetweenZeroAndOneOrNegative) {
  for (double ior : {0.5, -1.0, 0.999999}) {
    SCOPED_TRACE(ior);
    auto r = load_material([ior](auto& m) { m.ior(ior); });
    expect_invalid_field(r, "/materials/1/extensions/KHR_materials_ior/ior", "ior",
                         Json(ior).dump());
  }
  auto r = load_material([](auto& m) { m.set("/extensions/KHR_materials_ior/ior", "1.5"); });
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
}

TEST(GltfUpload, AcceptsIorZeroOneAndHuge) {
  for (double ior : {0.0, 1.0, 1e30, 1.5, 2.42}) {
    SCOPED_TRACE(ior);
    auto r = load_material([ior](auto& m) { m.ior(ior); });
    ASSERT_TRUE(r.ok()) << r.error().detail;
    EXPECT_EQ(r->materials[1].ior, ior);
  }
}

TEST(GltfUpload, ValidatesSpecular) {
  auto ok = load_material([](auto& m) { m.specular(0.25).specular_color(2, 0.5, 10); });
  ASSERT_TRUE(ok.ok()) << ok.error().detail;
  EXPECT_FLOAT_EQ(ok->materials[1].specular, 0.25f);
  EXPECT_EQ(ok->materials[1].specular_color, (std::array<float, 3>{2, 0.5f, 10}));
  expect_invalid_field(load_material([](auto& m) { m.specular(1.5); }),
                       "/materials/1/extensions/KHR_materials_specular/specularFactor",
                       "specularFactor", "1.5");
  expect_invalid_field(load_material([](auto& m) { m.specular_color(1, -1, 1); }),
                       "/materials/1/extensions/KHR_materials_specular/specularColorFactor/1",
                       "specularColorFactor[1]", "-1");
  auto huge = load_material([](auto& m) { m.specular_color(1, 1e300, 1); });
  EXPECT_ERROR(huge, ErrorCode::InvalidGltf);
}

TEST(GltfUpload, AppliesGltfDefaultsWhenFieldsAreAbsent) {
  auto r = load(gltf_text(R"({"asset":{"version":"2.0"},"materials":[{}]})"));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials.at(0);
  EXPECT_EQ(m.index, 0);
  EXPECT_EQ(m.name, "");
  EXPECT_EQ(m.base_color, (std::array<float, 4>{1, 1, 1, 1}));
  EXPECT_EQ(m.metallic, 1.0f);
  EXPECT_EQ(m.roughness, 1.0f);
  EXPECT_EQ(m.emissive, (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(m.emissive_strength, 1.0f);
  EXPECT_EQ(m.ior, 1.5);
  EXPECT_EQ(m.specular, 1.0f);
  EXPECT_EQ(m.specular_color, (std::array<float, 3>{1, 1, 1}));
  EXPECT_FALSE(m.texture(TextureSlot::BaseColor).present());
  EXPECT_TRUE(m.extensions.empty());
  EXPECT_FALSE(m.unlit);
  EXPECT_FALSE(m.spec_gloss);
  EXPECT_TRUE(m.warnings.empty());

  // An empty KHR_materials_ior / specular object keeps the defaults too.
  auto r2 = load_material(
      [](auto& m2) { m2.extension("KHR_materials_ior").extension("KHR_materials_specular"); });
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_EQ(r2->materials[1].ior, 1.5);
  EXPECT_EQ(r2->materials[1].specular, 1.0f);
}

TEST(GltfUpload, ReadsAllFactorsAndTextureSlots) {
  GltfBuilder b;
  const int t = b.texture(b.image_embedded(test::make_png(2, 2)));
  b.material("full")
      .base_color(0.1, 0.2, 0.3, 0.4)
      .metallic(0.25)
      .roughness(0.75)
      .emissive(0.5, 0.6, 0.7)
      .emissive_strength(8)
      .ior(1.76)
      .specular(0.5)
      .specular_color(1, 2, 3)
      .transmission(1)
      .base_color_texture(t, 1)
      .metallic_roughness_texture(t)
      .normal_texture(t, 0.5)
      .occlusion_texture(t, 0.25)
      .emissive_texture(t)
      .set("/extensions/KHR_materials_specular/specularTexture", {{"index", t}})
      .set("/extensions/KHR_materials_specular/specularColorTexture",
           {{"index", t}, {"texCoord", 2}});
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials.at(0);
  EXPECT_EQ(m.base_color, (std::array<float, 4>{0.1f, 0.2f, 0.3f, 0.4f}));
  EXPECT_FLOAT_EQ(m.metallic, 0.25f);
  EXPECT_FLOAT_EQ(m.roughness, 0.75f);
  EXPECT_EQ(m.emissive, (std::array<float, 3>{0.5f, 0.6f, 0.7f}));
  EXPECT_FLOAT_EQ(m.emissive_strength, 8.0f);
  EXPECT_DOUBLE_EQ(m.ior, 1.76);
  EXPECT_FLOAT_EQ(m.specular, 0.5f);
  EXPECT_EQ(m.specular_color, (std::array<float, 3>{1, 2, 3}));
  EXPECT_EQ(m.texture(TextureSlot::BaseColor).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::BaseColor).tex_coord, 1);
  EXPECT_EQ(m.texture(TextureSlot::MetallicRoughness).texture, t);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Normal).scale, 0.5f);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Occlusion).scale, 0.25f);
  EXPECT_EQ(m.texture(TextureSlot::Emissive).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::Specular).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::SpecularColor).tex_coord, 2);
  EXPECT_EQ(m.extensions,
            (std::vector<std::string>{"KHR_materials_emissive_strength", "KHR_materials_ior",
                                      "KHR_materials_specular", "KHR_materials_transmission"}));
}

TEST(GltfUpload, RejectsTextureIndexThatDoesNotExist) {
  auto r = load_material([](auto& m) { m.base_color_texture(3); });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/baseColorTexture/index", "index", "3");
  auto r2 = load_material([](auto& m) { m.set("/normalTexture", {{"texCoord", 0}}); });
  EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
  EXPECT_EQ(r2.error().pointer, "/materials/1/normalTexture/index");
  auto r3 = load_material([](auto& m) {
    m.set("/extensions/KHR_materials_specular/specularTexture", {{"index", 0}});
  });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

TEST(GltfUpload, RejectsMoreMaterialsThanTheLimit) {
  GltfBuilder b;
  b.materials(5);
  api::Limits l;
  l.max_materials = 5;
  EXPECT_TRUE(api::load_gltf(b.upload_gltf(), l).ok());
  l.max_materials = 4;
  auto r = api::load_gltf(b.upload_gltf(), l);
  EXPECT_ERROR(r, ErrorCode::LimitExceeded);
  EXPECT_NE(r.error().detail.find("max_materials"), std::string::npos);
}

// ---- materials: spec conflicts that still render ----------------------------------------------

TEST(GltfUpload, WarnsWhenIorIsCombinedWithUnlit) {
  auto r = load_material([](auto& m) { m.unlit().ior(1.33).specular(0.5); });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials[1];
  EXPECT_TRUE(m.unlit);
  const auto* w = find_warning(m.warnings, "ior_with_unlit");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/extensions/KHR_materials_ior");
  EXPECT_TRUE(has_warning(m.warnings, "specular_with_unlit"));
  EXPECT_TRUE(r->materials[0].warnings.empty());
}

TEST(GltfUpload, WarnsThatSpecGlossIsRenderedAsTheMetalRoughFallback) {
  auto r = load_material([](auto& m) {
    m.base_color(0.5, 0.5, 0.5, 1).spec_gloss({{"diffuseFactor", {1, 0, 0, 1}}}).ior(1.4);
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials[1];
  EXPECT_TRUE(m.spec_gloss);
  EXPECT_EQ(m.base_color, (std::array<float, 4>{0.5f, 0.5f, 0.5f, 1}));
  EXPECT_TRUE(has_warning(m.warnings, "spec_gloss_not_supported"));
  const auto* w = find_warning(m.warnings, "ior_with_spec_gloss");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/extensions/KHR_materials_ior");
}

// ---- extensionsRequired ----------------------------------------------------------------------

TEST(GltfUpload, RejectsRequiredExtensionThatChangesTheLook) {
  for (const char* ext :
       {"KHR_texture_basisu", "EXT_texture_webp", "KHR_materials_anisotropy",
        "KHR_materials_diffuse_transmission", "KHR_materials_pbrSpecularGlossiness", "VENDOR_x"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material();
    b.require_extension("KHR_materials_ior").require_extension(ext);
    auto r = load(b.upload_gltf());
    EXPECT_ERROR(r, ErrorCode::UnsupportedExtension);
    EXPECT_NE(r.error().detail.find(ext), std::string::npos);
    EXPECT_EQ(r.error().pointer, "/extensionsRequired/1");
    EXPECT_EQ(api::http_status(r.error().code), 422);
  }
}

TEST(GltfUpload, AcceptsRequiredExtensionsTheRendererNowDraws) {
  for (const char* ext :
       {"KHR_texture_transform", "KHR_materials_transmission", "KHR_materials_volume",
        "KHR_materials_dispersion", "KHR_materials_clearcoat", "KHR_materials_iridescence",
        "KHR_materials_sheen"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material();
    b.require_extension(ext);
    auto r = load(b.upload_gltf());
    ASSERT_TRUE(r.ok()) << r.error().detail;
    EXPECT_TRUE(r->warnings.empty());
  }
}

TEST(GltfUpload, WarnsAboutUsedExtensionsItDoesNotRender) {
  GltfBuilder b;
  b.material().extension("KHR_materials_anisotropy", {{"anisotropyStrength", 1.0}});
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->materials[0].warnings.size(), 1u);
  EXPECT_EQ(r->materials[0].warnings[0].code, "extension_not_rendered");
  EXPECT_EQ(r->materials[0].warnings[0].pointer,
            "/materials/0/extensions/KHR_materials_anisotropy");
}

TEST(GltfUpload, AcceptsRequiredExtensionsItRendersOrIgnores) {
  GltfBuilder b;
  b.material().unlit();
  for (const char* ext : {"KHR_materials_ior", "KHR_materials_specular", "KHR_materials_unlit",
                          "KHR_materials_emissive_strength"}) {
    b.require_extension(ext);
  }
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());

  GltfBuilder c;
  c.material();
  c.require_extension("KHR_draco_mesh_compression").require_extension("KHR_lights_punctual");
  auto r2 = load(c.upload_gltf());
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  ASSERT_EQ(r2->warnings.size(), 2u);
  EXPECT_EQ(r2->warnings[0].code, "required_extension_ignored");
  EXPECT_EQ(r2->warnings[0].pointer, "/extensionsRequired/0");
}

TEST(GltfUpload, RefusesRequiredSpecGlossNamingTheFallbackItWouldShow) {
  GltfBuilder b;
  b.material().spec_gloss();
  b.require_extension("KHR_materials_pbrSpecularGlossiness");
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(r.error().pointer, "/extensionsRequired/0");
  EXPECT_NE(r.error().detail.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos);
  EXPECT_NE(r.error().detail.find("fallback"), std::string::npos) << r.error().detail;

  // Used but not required: the fallback renders, with a warning.
  GltfBuilder c;
  c.material().spec_gloss();
  c.use_extension("KHR_materials_pbrSpecularGlossiness");
  auto r2 = load(c.upload_gltf());
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_TRUE(r2->materials[0].spec_gloss);
  EXPECT_TRUE(has_warning(r2->materials[0].warnings, "spec_gloss_not_supported"));
}

// ---- robustness ------------------------------------------------------------------------------

TEST(GltfUpload, AcceptsGlbJsonChunkPaddedWithNuls) {
  std::string json = minimal_json();
  while (json.size() % 4 != 0) json += '\0';
  json += std::string(4, '\0');
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}})));
  ASSERT_TRUE(r.ok()) << r.error().detail;
}

TEST(GltfUpload, ParserMessagesAreSanitisedBeforeTheyReachAnError) {
  EXPECT_EQ(api::gltf_detail::sanitize_text("a\x01"
                                            "b\nsecond line"),
            "a?b");
  EXPECT_EQ(api::gltf_detail::sanitize_text(std::string(500, 'x'), 10), "xxxxxxxxxx...");
}

// Deterministic mutation smoke test (run it under SWATCHD_SANITIZE=ON): flipped, truncated and
// duplicated bytes of a valid GLB and .gltf never crash, hang or throw.
TEST(GltfUpload, SurvivesRandomByteMutations) {
  GltfBuilder b;
  b.material("a").base_color(0.5, 0.5, 0.5, 1).ior(1.4).specular(0.5);
  b.material("b").base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  b.material("c").unlit();
  const std::string seeds[] = {b.glb(), b.gltf_json()};
  std::mt19937 rng(1234);
  int ok = 0, failed = 0;
  for (int s = 0; s < 2; ++s) {
    for (int iter = 0; iter < 1500; ++iter) {
      std::string doc = seeds[s];
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !doc.empty(); ++e) {
        const std::size_t pos = rng() % doc.size();
        switch (rng() % 4) {
          case 0:
            doc[pos] = static_cast<char>(rng() & 0xff);
            break;
          case 1:
            doc.resize(pos);
            break;
          case 2:
            doc.insert(pos, doc.substr(pos, rng() % 16));
            break;
          default:
            doc[pos] = "[]{}\":,0-9e"[rng() % 12];
            break;
        }
      }
      api::Upload up = s == 0 ? glb_bytes(doc) : gltf_text(doc);
      auto r = load(up);
      (r.ok() ? ok : failed)++;
    }
  }
  EXPECT_GT(failed, 0);
  SUCCEED() << ok << " loaded, " << failed << " rejected";
}

// ---- fixtures sanity -------------------------------------------------------------------------

TEST(GltfFixtures, PngHasSignatureIhdrAndValidCrc) {
  const std::string png = test::make_png(2, 2);
  ASSERT_GE(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  // CRC of the IHDR chunk covers type + 13 data bytes.
  const std::uint32_t crc = test::crc32(png.substr(12, 17));
  const auto b = [&](int i) { return std::uint32_t(std::uint8_t(png[29 + i])); };
  EXPECT_EQ(crc, (b(0) << 24) | (b(1) << 16) | (b(2) << 8) | b(3));
  EXPECT_EQ(test::crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(test::base64_encode("foob"), "Zm9vYg==");
}

TEST(GltfFixtures, GlbIsPaddedAndHasExactLength) {
  GltfBuilder b;
  b.material("x").base_color_texture(b.texture(b.image_embedded("abc")));
  const std::string glb = b.glb();
  EXPECT_EQ(glb.size() % 4, 0u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(test::le32(static_cast<std::uint32_t>(glb.size())), glb.substr(8, 4));
}

}  // namespace
