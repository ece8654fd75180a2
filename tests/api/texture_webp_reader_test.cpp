// EXT_texture_webp in the upload reader: the extension's `source` is the texture's image and the
// core `source` its fallback unless the extension is required; a bad `source` is rejected with
// its pointer, never ignored; WebP bytes pass the magic check (RIFF....WEBP).
#include "tests/api/upload_test_support.hpp"

namespace swatchd::upload_test {
namespace {

// "RIFF" size "WEBP": enough for the magic check (api/ never decodes).
std::string webp_magic() {
  return std::string("RIFF\x1a\0\0\0WEBPVP8L", 16) + std::string(14, '\0');
}

GltfBuilder with_webp(Json extension, bool required = false) {
  GltfBuilder b;
  const int png = b.image_embedded(test::make_png(2, 2));
  b.image_embedded(webp_magic(), "image/webp");
  b.material("m").base_color_texture(b.texture(png));
  b.patch("/textures/0/extensions", Json{{"EXT_texture_webp", std::move(extension)}});
  b.use_extension("EXT_texture_webp");
  if (required) b.require_extension("EXT_texture_webp");
  return b;
}

TEST(TextureWebpReader, TheExtensionsSourceIsTheImageAndTheCoreSourceItsFallback) {
  auto r = load(with_webp({{"source", 1}}).upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->textures.at(0).image, 1);
  EXPECT_EQ(r->textures.at(0).fallback_image, 0);
  EXPECT_TRUE(r->images.at(1).available);
  EXPECT_TRUE(r->warnings.empty()) << r->warnings[0].detail;
  EXPECT_EQ(r->materials.at(0).texture(TextureSlot::BaseColor).texture, 0);
}

TEST(TextureWebpReader, RequiredItHasNoFallback) {
  auto r = load(with_webp({{"source", 1}}, true).upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->textures.at(0).image, 1);
  EXPECT_EQ(r->textures.at(0).fallback_image, -1);
}

TEST(TextureWebpReader, ABadSourceIsRejectedWithItsPointer) {
  struct Case {
    Json extension;
    std::string pointer;
  };
  for (const Case& c : {Case{{{"source", 2}}, "/textures/0/extensions/EXT_texture_webp/source"},
                        Case{{{"source", -1}}, "/textures/0/extensions/EXT_texture_webp/source"},
                        Case{{{"source", "1"}}, "/textures/0/extensions/EXT_texture_webp/source"},
                        Case{Json::object(), "/textures/0/extensions/EXT_texture_webp/source"},
                        Case{Json(1), "/textures/0/extensions/EXT_texture_webp"}}) {
    SCOPED_TRACE(c.extension.dump());
    auto r = load(with_webp(c.extension).upload_glb());
    EXPECT_ERROR(r, ErrorCode::InvalidGltf);
    EXPECT_EQ(r.error().pointer, c.pointer) << r.error().detail;
    EXPECT_EQ(api::http_status(r.error().code), 422);
  }
}

TEST(TextureWebpReader, AnUnavailableWebpImageFallsBackToTheCoreSource) {
  GltfBuilder b = with_webp({{"source", 1}});
  b.mutate([](Json& d) { d["images"][1] = {{"uri", "missing.webp"}}; });
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->textures.at(0).image, 0);  // the PNG
  EXPECT_TRUE(find_warning(r->warnings, "image_missing"));
  EXPECT_TRUE(r->materials.at(0).warnings.empty());  // the slot keeps a texture
}

TEST(TextureWebpReader, WebpBytesPassTheMagicCheckAndAMismatchedMimeIsAWarning) {
  GltfBuilder b;
  b.material("m").base_color_texture(b.texture(b.image_embedded(webp_magic(), "image/png")));
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->images.at(0).available);
  const auto* w = find_warning(r->warnings, "image_mime_mismatch");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->detail.find("WebP"), std::string::npos) << w->detail;
}

}  // namespace
}  // namespace swatchd::upload_test
