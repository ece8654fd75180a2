// The GLB container (api/glb.hpp, threat T3 of docs/threats.md): header and chunks checked with
// exact arithmetic before anything reads them.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/glb.hpp"
#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

std::string minimal_json() {
  return R"({"asset":{"version":"2.0"},"materials":[{"name":"a"}]})";
}

std::string padded(std::string s, char pad = ' ') {
  while (s.size() % 4 != 0) s += pad;
  return s;
}

TEST(Glb, LoadsAMinimalGlb) {
  auto r = load(glb_bytes(test::make_glb(minimal_json())));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.at(0).name, "a");
}

TEST(Glb, AcceptsGlbJsonChunkPaddedWithNuls) {
  std::string json = minimal_json();
  while (json.size() % 4 != 0) json += '\0';
  json += std::string(4, '\0');
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}})));
  ASSERT_TRUE(r.ok()) << r.error().detail;
}

TEST(Glb, IgnoresUnknownGlbChunksAfterTheBinChunk) {
  const std::string json = padded(minimal_json());
  auto r = load(glb_bytes(test::make_glb_raw(
      {{test::kChunkJson, json}, {test::kChunkBin, std::string(8, '\0')}, {0x12345678u, "abcd"}})));
  ASSERT_TRUE(r.ok()) << r.error().detail;
}

TEST(Glb, RejectsTruncatedGlbHeader) {
  const std::string glb = test::make_glb(minimal_json());
  for (std::size_t n : {0u, 4u, 7u, 11u}) {
    auto r = load(glb_bytes(glb.substr(0, n)));
    EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  }
}

TEST(Glb, RejectsGlbWithBadMagic) {
  std::string glb = test::make_glb(minimal_json());
  glb[0] = 'x';
  auto r = load(glb_bytes(glb));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("magic"), std::string::npos);
}

TEST(Glb, RejectsGlbWithBadVersion) {
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, padded(minimal_json())}}, 1)));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("version"), std::string::npos);
}

TEST(Glb, RejectsGlbLengthMismatch) {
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

TEST(Glb, RejectsBinChunkLengthPastEndByItsHeaderSize) {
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

TEST(Glb, RejectsMisalignedGlbChunk) {
  std::string json = minimal_json();
  while (json.size() % 4 != 2) json += ' ';  // length not a multiple of 4
  ASSERT_NE(json.size() % 4, 0u);
  auto r = load(glb_bytes(test::make_glb_raw({{test::kChunkJson, json}})));
  EXPECT_ERROR(r, ErrorCode::MalformedUpload);
  EXPECT_NE(r.error().detail.find("multiple of 4"), std::string::npos) << r.error().detail;
}

TEST(Glb, RejectsGlbWithoutJsonChunk) {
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

TEST(Glb, RejectsDuplicateAndMisplacedGlbChunks) {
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

// ---- parse_glb alone ----------------------------------------------------------------------------

TEST(Glb, ParseGlbReturnsTheJsonWithoutPaddingAndTheBinChunk) {
  const std::string json = padded(minimal_json());
  const std::string bin = "0123456789abcdef";
  // parse_glb's parts are views into the bytes, which must outlive them.
  const std::string glb = test::make_glb_raw({{test::kChunkJson, json}, {test::kChunkBin, bin}});
  auto parts = api::upload::parse_glb(glb);
  ASSERT_TRUE(parts.ok()) << parts.error().detail;
  EXPECT_EQ(parts->json, json);
  EXPECT_TRUE(parts->has_bin);
  EXPECT_EQ(parts->bin, bin);
  const std::string json_only = test::make_glb_raw({{test::kChunkJson, json}});
  auto without_bin = api::upload::parse_glb(json_only);
  ASSERT_TRUE(without_bin.ok());
  EXPECT_FALSE(without_bin->has_bin);
}

TEST(Glb, ParseGlbNamesTheChunkAndItsOffset) {
  const std::string json = padded(minimal_json());
  const std::string glb = test::make_glb_raw({{test::kChunkJson, json}, {test::kChunkJson, json}});
  auto r = api::upload::parse_glb(glb);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::MalformedUpload);
  const std::string where = "GLB chunk 1 (at byte " + std::to_string(20 + json.size()) + ")";
  EXPECT_NE(r.error().detail.find(where), std::string::npos) << r.error().detail;
}

}  // namespace
