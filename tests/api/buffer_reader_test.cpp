// The buffers (api/buffer_reader.hpp): byteLength rules (threat T5 of docs/threats.md), bytes from
// the GLB BIN chunk or a part, and missing buffers as warnings.
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// ---- structure
// ------------------------------------------------------------------------------------

TEST(BufferReader, RejectsBufferByteLengthZeroAndNegative) {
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

TEST(BufferReader, AcceptsBufferByteLengthOne) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded("x")));
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);  // "x" is not PNG, JPEG or WebP
  EXPECT_TRUE(has_warning(r->warnings, "image_format_unsupported"));
}

TEST(BufferReader, RejectsGlbBufferWithoutBinChunkWhenAnImageNeedsIt) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  const std::string json = b.document(true).dump();
  auto r = load(glb_bytes(test::make_glb(json)));  // no BIN chunk
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/buffers/0");
}

TEST(BufferReader, RejectsBufferByteLengthLargerThanTheBinChunk) {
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

// ---- missing buffers
// ------------------------------------------------------------------------------

TEST(BufferReader, MissingMeshBufferIsAWarningAndMaterialsStillLoad) {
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

TEST(BufferReader, PresentMeshBufferIsDroppedSilently) {
  GltfBuilder b;
  b.material("red");
  b.mesh_with_external_buffer("mesh.bin", 36, std::string(36, '\0'));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());
}

TEST(BufferReader, MissingImageBufferMakesItsImagesUnavailable) {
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

}  // namespace
