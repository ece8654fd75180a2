// The images (api/image_reader.hpp): bufferView ranges inside their buffer (T4), bytes copied and
// never decoded (T6), PNG and JPEG by magic only (T7; labels of docs/threats.md), missing images
// as warnings.
#include <chrono>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

api::Expected<api::Asset> load_with_view(Json offset, Json length, bool glb) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::make_png(2, 2))));
  if (!offset.is_null()) b.patch("/bufferViews/0/byteOffset", offset);
  if (!length.is_null()) b.patch("/bufferViews/0/byteLength", length);
  return load(glb ? b.upload_glb() : b.upload_gltf());
}

// ---- T4: bufferView ranges
// ------------------------------------------------------------------------

TEST(ImageReader, RejectsImageBufferViewOffsetsFarPastTheBuffer) {
  for (bool glb : {true, false}) {
    for (Json offset : {Json(1ull << 40), Json(1ull << 31), Json(1ull << 32), Json(UINT64_MAX)}) {
      SCOPED_TRACE(offset.dump());
      auto r = load_with_view(offset, Json(), glb);
      EXPECT_ERROR(r, ErrorCode::InvalidGltf);
      EXPECT_EQ(r.error().pointer, "/bufferViews/0/byteOffset");
    }
  }
}

TEST(ImageReader, RejectsImageBufferViewLengthPastTheEnd) {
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

TEST(ImageReader, AcceptsImageBufferViewEndingExactlyAtTheBufferEnd) {
  GltfBuilder b;
  const std::string png = test::make_png(2, 2);
  b.material().base_color_texture(b.texture(b.image_embedded(png)));
  ASSERT_EQ(b.binary().size(), png.size());
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->images[0].bytes, png);
}

TEST(ImageReader, RejectsImageWithUnknownBufferViewOrBuffer) {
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

// ---- T6: no decoding
// ------------------------------------------------------------------------------

TEST(ImageReader, DoesNotDecodeABombPngHeader) {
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

TEST(ImageReader, ManyImagesAreCopiedNotDecoded) {
  GltfBuilder b;
  const std::string png = test::make_png(2, 2);
  for (int i = 0; i < 100; ++i) b.texture(b.image_embedded(png));
  b.material().base_color_texture(99);
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->images.size(), 100u);
  for (const auto& im : r->images) EXPECT_EQ(im.bytes, png);
}

// ---- T7: magic bytes
// ------------------------------------------------------------------------------

TEST(ImageReader, AcceptsJpegMagicAndWarnsOnMismatchedMime) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_embedded(test::fake_jpeg(), "image/png")));
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images[0].available);
  EXPECT_TRUE(has_warning(r->warnings, "image_mime_mismatch"));
}

TEST(ImageReader, MarksNonPngNonJpegImagesUnavailableWithAWarning) {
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

// ---- missing images
// -------------------------------------------------------------------------------

TEST(ImageReader, MissingImageIsUnavailableWithAWarningNotAnError) {
  GltfBuilder b;
  b.material().base_color_texture(b.texture(b.image_external("missing.png", std::nullopt)));
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->images[0].available);
  EXPECT_TRUE(has_warning(r->warnings, "image_missing"));
}

}  // namespace
