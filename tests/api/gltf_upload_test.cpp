// load_gltf end to end (api/gltf_upload.hpp): input kinds, the document's top level, limits,
// robustness, dropped textures and how material warnings reach the plan. The steps have their
// own tests (uri_policy, json_read, glb, buffer_reader, image_reader, material_*, ...).
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_tinygltf.hpp"
#include "api/gltf_upload.hpp"
#include "api/material.hpp"
#include "api/options.hpp"
#include "api/plan.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// ---- input kinds and the top level
// ----------------------------------------------------------------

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

// ---- dropped textures
// -----------------------------------------------------------------------------

TEST(GltfUpload, TextureWhoseImageIsNotUploadedIsDroppedWithTextureMissing) {
  GltfBuilder b;
  const int present = b.texture(b.image_external("wood.png", test::make_png(2, 2)));
  const int missing = b.texture(b.image_external("bump.png", std::nullopt));
  b.material("wood")
      .base_color_texture(present)
      .normal_texture(missing, 0.5)
      .extension("KHR_materials_clearcoat",
                 {{"clearcoatFactor", 1}, {"clearcoatNormalTexture", {{"index", missing}}}});
  auto r = load(b.upload_gltf());  // a .gltf sent with wood.png but without bump.png
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials[0];
  EXPECT_EQ(m.texture(TextureSlot::BaseColor).texture, present);
  EXPECT_FALSE(m.texture(TextureSlot::Normal).present());
  EXPECT_FALSE(m.texture(TextureSlot::ClearcoatNormal).present());
  EXPECT_FLOAT_EQ(m.clearcoat, 1.0f);
  int count = 0;
  for (const auto& w : m.warnings) {
    if (w.code != "texture_missing") continue;
    ++count;
    EXPECT_NE(w.detail.find("/images/1"), std::string::npos) << w.detail;
  }
  EXPECT_EQ(count, 2);
  const auto* normal = find_warning(m.warnings, "texture_missing");
  ASSERT_NE(normal, nullptr);
  EXPECT_EQ(normal->pointer, "/materials/0/normalTexture");
  EXPECT_NE(normal->detail.find("normalTexture"), std::string::npos) << normal->detail;
  EXPECT_EQ(m.warnings.back().pointer,
            "/materials/0/extensions/KHR_materials_clearcoat/clearcoatNormalTexture");
  EXPECT_NE(m.warnings.back().detail.find("clearcoatNormalTexture"), std::string::npos);
  // The asset-level warning about the image itself stays.
  const auto* image = find_warning(r->warnings, "image_missing");
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->pointer, "/images/1/uri");
}

TEST(GltfUpload, TextureWithoutSourceOrUndecodableImageIsDropped) {
  GltfBuilder b;
  b.patch("/textures", Json::array({Json::object()}));  // no source (e.g. only a basisu source)
  b.material().extension("KHR_materials_sheen", {{"sheenColorTexture", {{"index", 0}}}});
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FALSE(r->materials[0].texture(TextureSlot::SheenColor).present());
  const auto* w = find_warning(r->materials[0].warnings, "texture_missing");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/0/extensions/KHR_materials_sheen/sheenColorTexture");

  GltfBuilder gif;
  gif.material().emissive_texture(
      gif.texture(gif.image_external("a.gif", std::string("GIF89a\x01\0\x01\0", 10), "image/gif")));
  auto r2 = load(gif.upload_gltf());
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_FALSE(r2->materials[0].texture(TextureSlot::Emissive).present());
  EXPECT_NE(find_warning(r2->materials[0].warnings, "texture_missing"), nullptr);
  EXPECT_NE(find_warning(r2->warnings, "image_format_unsupported"), nullptr);
}

TEST(GltfUpload, DropUnavailableTexturesIsIdempotentAndCanBeRerun) {
  GltfBuilder b;
  const int t = b.texture(b.image_embedded(test::make_png(2, 2)));
  b.material().base_color_texture(t).extension("KHR_materials_transmission",
                                               {{"transmissionTexture", {{"index", t}}}});
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  api::Asset asset = std::move(*r);
  EXPECT_TRUE(asset.materials[0].warnings.empty());
  api::drop_unavailable_textures(asset);
  EXPECT_TRUE(asset.materials[0].warnings.empty());
  // A later decode failure marks the image unavailable: re-running drops both slots once.
  asset.images[0].available = false;
  api::drop_unavailable_textures(asset);
  api::drop_unavailable_textures(asset);
  EXPECT_FALSE(asset.materials[0].texture(TextureSlot::BaseColor).present());
  EXPECT_FALSE(asset.materials[0].texture(TextureSlot::Transmission).present());
  EXPECT_EQ(asset.materials[0].warnings.size(), 2u);
}

// ---- warnings reach the swatches (what strict=true refuses)
// ---------------------------------------

TEST(GltfUpload, MaterialWarningsFlowIntoEverySwatchOfThePlan) {
  GltfBuilder b;
  b.material("disp").extension("KHR_materials_dispersion", {{"dispersion", 0.3}});
  b.material("glass").transmission(1).extension("KHR_materials_volume", {{"thicknessFactor", 1}});
  auto asset = load(b.upload_gltf());
  ASSERT_TRUE(asset.ok()) << asset.error().detail;
  auto options = api::parse_options({{"ior", "material,0"}, {"strict", "true"}}, api::Limits{});
  ASSERT_TRUE(options.ok()) << options.error().detail;
  auto plan = api::plan_swatches(*asset, *options, api::Limits{});
  ASSERT_TRUE(plan.ok()) << plan.error().detail;
  ASSERT_EQ(plan->swatches.size(), 4u);
  EXPECT_NE(find_warning(plan->swatches[0].warnings, "dispersion_without_volume"), nullptr);
  EXPECT_NE(find_warning(plan->swatches[1].warnings, "dispersion_without_volume"), nullptr);
  // The glass asked for at ior = 0: the plan warns (its own IOR is 1.5, so the material does not).
  EXPECT_TRUE(plan->swatches[2].warnings.empty());
  const auto* w = find_warning(plan->swatches[3].warnings, "ior_zero_with_volume");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1");
}

// ---- robustness
// -----------------------------------------------------------------------------------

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

// ---- slot pointers --------------------------------------------------------------------------

TEST(SlotPointer, NamesTheTextureInfoOfEverySlot) {
  EXPECT_EQ(api::slot_pointer(2, TextureSlot::BaseColor),
            "/materials/2/pbrMetallicRoughness/baseColorTexture");
  EXPECT_EQ(api::slot_pointer(0, TextureSlot::MetallicRoughness),
            "/materials/0/pbrMetallicRoughness/metallicRoughnessTexture");
  EXPECT_EQ(api::slot_pointer(1, TextureSlot::Occlusion), "/materials/1/occlusionTexture");
  EXPECT_EQ(api::slot_pointer(1, TextureSlot::SpecularColor),
            "/materials/1/extensions/KHR_materials_specular/specularColorTexture");
  EXPECT_EQ(api::slot_pointer(1, TextureSlot::Thickness),
            "/materials/1/extensions/KHR_materials_volume/thicknessTexture");
  EXPECT_EQ(api::slot_pointer(1, TextureSlot::IridescenceThickness),
            "/materials/1/extensions/KHR_materials_iridescence/iridescenceThicknessTexture");
  EXPECT_EQ(api::slot_pointer(-1, TextureSlot::BaseColor), "");
  // Every slot's pointer ends in its textureInfo's name.
  for (int s = 0; s < api::kTextureSlotCount; ++s) {
    const auto slot = static_cast<TextureSlot>(s);
    const std::string p = api::slot_pointer(3, slot);
    const std::string name = api::texture_slot_name(slot);
    EXPECT_EQ(p.rfind("/materials/3/", 0), 0u) << p;
    ASSERT_GE(p.size(), name.size()) << p;
    EXPECT_EQ(p.substr(p.size() - name.size()), name) << p;
  }
}

}  // namespace
