// load_gltf on the material extensions the renderer draws (transmission, volume, dispersion,
// clearcoat, iridescence, sheen, KHR_texture_transform), samplers, the spec-conflict warnings, the
// extensionsRequired policy and dropped textures; plus plan_swatches' ior = 0 / volume warning.
// Every value is read as the extension's schema says, every default applies when a field is
// absent, and every value the schema forbids is refused with the JSON pointer of the field.
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "api/options.hpp"
#include "api/plan.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using api::ErrorCode;
using api::TextureSlot;
using test::GltfBuilder;
using test::Json;
using test::MaterialBuilder;

api::Expected<api::Asset> load(const api::Upload& up) {
  return api::load_gltf(up, api::Limits{});
}

const api::Warning* find_warning(const api::Warnings& warnings, const std::string& code) {
  for (const auto& w : warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

// Material 1 of a two-material asset (material 0 is plain) with one embedded PNG texture (0).
api::Expected<api::Asset> load_material(const std::function<void(MaterialBuilder&)>& fn) {
  GltfBuilder b;
  b.texture(b.image_embedded(test::make_png(2, 2)));
  b.material("plain");
  fn(b.material("under test"));
  return load(b.upload_glb());
}

const api::Material& material_of(const api::Expected<api::Asset>& r) {
  return r->materials.at(1);
}

void expect_rejected(const api::Expected<api::Asset>& r, const std::string& pointer,
                     const std::string& field, const std::string& rule) {
  ASSERT_FALSE(r.ok()) << "expected a rejection at " << pointer;
  EXPECT_EQ(r.error().code, ErrorCode::InvalidGltf) << r.error().detail;
  EXPECT_EQ(r.error().pointer, pointer) << r.error().detail;
  EXPECT_NE(r.error().detail.find(field), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find(rule), std::string::npos) << r.error().detail;
}

const std::string kM = "/materials/1/extensions/";

// ---- defaults --------------------------------------------------------------------------------

TEST(MaterialExtensions, DefaultsWithoutAnyExtension) {
  auto r = load_material([](MaterialBuilder&) {});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_EQ(m.transmission, 0.0f);
  EXPECT_EQ(m.thickness, 0.0f);
  EXPECT_TRUE(std::isinf(m.attenuation_distance) && m.attenuation_distance > 0);
  EXPECT_EQ(m.attenuation_color, (std::array<float, 3>{1, 1, 1}));
  EXPECT_FALSE(m.volume);
  EXPECT_EQ(m.dispersion, 0.0f);
  EXPECT_EQ(m.clearcoat, 0.0f);
  EXPECT_EQ(m.clearcoat_roughness, 0.0f);
  EXPECT_EQ(m.iridescence, 0.0f);
  EXPECT_EQ(m.iridescence_ior, 1.3f);
  EXPECT_EQ(m.iridescence_thickness_min, 100.0f);
  EXPECT_EQ(m.iridescence_thickness_max, 400.0f);
  EXPECT_EQ(m.sheen_color, (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(m.sheen_roughness, 0.0f);
  for (const auto& t : m.textures) {
    EXPECT_FALSE(t.present());
    EXPECT_FALSE(t.transform.present);
  }
  EXPECT_TRUE(m.warnings.empty());
}

TEST(MaterialExtensions, EmptyExtensionObjectsKeepTheDefaults) {
  auto r = load_material([](MaterialBuilder& m) {
    for (const char* e :
         {"KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_clearcoat",
          "KHR_materials_iridescence", "KHR_materials_sheen"})
      m.extension(e, Json::object());
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_TRUE(m.volume);  // present, even empty
  EXPECT_EQ(m.thickness, 0.0f);
  EXPECT_TRUE(std::isinf(m.attenuation_distance));
  EXPECT_EQ(m.attenuation_color, (std::array<float, 3>{1, 1, 1}));
  EXPECT_EQ(m.transmission, 0.0f);
  EXPECT_EQ(m.clearcoat, 0.0f);
  EXPECT_EQ(m.iridescence_ior, 1.3f);
  EXPECT_EQ(m.iridescence_thickness_min, 100.0f);
  EXPECT_EQ(m.iridescence_thickness_max, 400.0f);
  EXPECT_EQ(m.sheen_color, (std::array<float, 3>{0, 0, 0}));
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0].code;  // all drawn: no extension_not_rendered
  EXPECT_EQ(m.extensions.size(), 5u);
}

// ---- each extension read ---------------------------------------------------------------------

TEST(MaterialExtensions, ReadsTransmission) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension(
        "KHR_materials_transmission",
        {{"transmissionFactor", 0.75}, {"transmissionTexture", {{"index", 0}, {"texCoord", 1}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_FLOAT_EQ(m.transmission, 0.75f);
  EXPECT_EQ(m.texture(TextureSlot::Transmission).texture, 0);
  EXPECT_EQ(m.texture(TextureSlot::Transmission).tex_coord, 1);
}

TEST(MaterialExtensions, ReadsVolume) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"thicknessFactor", 2.5},
                                         {"thicknessTexture", {{"index", 0}}},
                                         {"attenuationDistance", 0.125},
                                         {"attenuationColor", {0.1, 0.5, 1.0}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_TRUE(m.volume);
  EXPECT_FLOAT_EQ(m.thickness, 2.5f);
  EXPECT_EQ(m.texture(TextureSlot::Thickness).texture, 0);
  EXPECT_EQ(m.attenuation_distance, 0.125);
  EXPECT_EQ(m.attenuation_color, (std::array<float, 3>{0.1f, 0.5f, 1.0f}));
}

TEST(MaterialExtensions, ReadsDispersionOnAVolume) {
  auto r = load_material([](MaterialBuilder& m) {
    m.transmission(1)
        .extension("KHR_materials_volume", {{"thicknessFactor", 1}})
        .extension("KHR_materials_dispersion", {{"dispersion", 2.04}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FLOAT_EQ(material_of(r).dispersion, 2.04f);  // > 1 is valid (exaggerated)
  EXPECT_TRUE(material_of(r).warnings.empty());
}

TEST(MaterialExtensions, ReadsClearcoat) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_clearcoat",
                {{"clearcoatFactor", 0.5},
                 {"clearcoatTexture", {{"index", 0}}},
                 {"clearcoatRoughnessFactor", 0.25},
                 {"clearcoatRoughnessTexture", {{"index", 0}, {"texCoord", 2}}},
                 {"clearcoatNormalTexture", {{"index", 0}, {"scale", -0.5}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_FLOAT_EQ(m.clearcoat, 0.5f);
  EXPECT_FLOAT_EQ(m.clearcoat_roughness, 0.25f);
  EXPECT_EQ(m.texture(TextureSlot::Clearcoat).texture, 0);
  EXPECT_EQ(m.texture(TextureSlot::ClearcoatRoughness).tex_coord, 2);
  EXPECT_EQ(m.texture(TextureSlot::ClearcoatNormal).texture, 0);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::ClearcoatNormal).scale, -0.5f);
}

TEST(MaterialExtensions, ReadsIridescence) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_iridescence", {{"iridescenceFactor", 0.8},
                                              {"iridescenceTexture", {{"index", 0}}},
                                              {"iridescenceIor", 1.8},
                                              {"iridescenceThicknessMinimum", 0},
                                              {"iridescenceThicknessMaximum", 1200},
                                              {"iridescenceThicknessTexture", {{"index", 0}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_FLOAT_EQ(m.iridescence, 0.8f);
  EXPECT_FLOAT_EQ(m.iridescence_ior, 1.8f);
  EXPECT_EQ(m.iridescence_thickness_min, 0.0f);
  EXPECT_EQ(m.iridescence_thickness_max, 1200.0f);
  EXPECT_TRUE(m.texture(TextureSlot::Iridescence).present());
  EXPECT_TRUE(m.texture(TextureSlot::IridescenceThickness).present());
}

TEST(MaterialExtensions, IridescenceMinimumAboveMaximumIsAllowed) {
  // The schema bounds each at >= 0 only; the thickness interpolates between them either way.
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_iridescence",
                {{"iridescenceThicknessMinimum", 500}, {"iridescenceThicknessMaximum", 100}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(material_of(r).iridescence_thickness_min, 500.0f);
  EXPECT_EQ(material_of(r).iridescence_thickness_max, 100.0f);
}

TEST(MaterialExtensions, ReadsSheen) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_sheen", {{"sheenColorFactor", {1.0, 0.5, 0.0}},
                                        {"sheenColorTexture", {{"index", 0}}},
                                        {"sheenRoughnessFactor", 0.3},
                                        {"sheenRoughnessTexture", {{"index", 0}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_EQ(m.sheen_color, (std::array<float, 3>{1.0f, 0.5f, 0.0f}));
  EXPECT_FLOAT_EQ(m.sheen_roughness, 0.3f);
  EXPECT_TRUE(m.texture(TextureSlot::SheenColor).present());
  EXPECT_TRUE(m.texture(TextureSlot::SheenRoughness).present());
}

TEST(MaterialExtensions, TransmissionOnAMetalIsValidWithoutWarning) {
  auto r = load_material([](MaterialBuilder& m) { m.metallic(1).transmission(1); });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FLOAT_EQ(material_of(r).transmission, 1.0f);
  EXPECT_TRUE(material_of(r).warnings.empty());
}

// ---- each rejection names its pointer and rule ----------------------------------------------

struct Bad {
  const char* ext;
  const char* field;
  Json value;
  const char* rule;
};

TEST(MaterialExtensions, RejectsValuesTheSchemasForbid) {
  const Bad cases[] = {
      {"KHR_materials_transmission", "transmissionFactor", 1.5, "outside [0.0, 1.0]"},
      {"KHR_materials_transmission", "transmissionFactor", -0.1, "outside [0.0, 1.0]"},
      {"KHR_materials_transmission", "transmissionFactor", "1", "not a number"},
      {"KHR_materials_volume", "thicknessFactor", -1, "outside [0.0, inf]"},
      {"KHR_materials_volume", "thicknessFactor", 1e300, "does not fit a float"},
      {"KHR_materials_volume", "attenuationDistance", 0, "must be > 0"},
      {"KHR_materials_volume", "attenuationDistance", -2, "must be > 0"},
      {"KHR_materials_volume", "attenuationDistance", 1e-45, "does not fit a float"},
      {"KHR_materials_volume", "attenuationDistance", 1e300, "does not fit a float"},
      {"KHR_materials_volume", "attenuationDistance", nullptr, "not a number"},
      {"KHR_materials_dispersion", "dispersion", -0.5, "outside [0.0, inf]"},
      {"KHR_materials_clearcoat", "clearcoatFactor", 2, "outside [0.0, 1.0]"},
      {"KHR_materials_clearcoat", "clearcoatRoughnessFactor", -1, "outside [0.0, 1.0]"},
      {"KHR_materials_iridescence", "iridescenceFactor", 1.01, "outside [0.0, 1.0]"},
      {"KHR_materials_iridescence", "iridescenceIor", 0.99, "outside [1.0, inf]"},
      {"KHR_materials_iridescence", "iridescenceIor", 0, "outside [1.0, inf]"},
      {"KHR_materials_iridescence", "iridescenceThicknessMinimum", -1, "outside [0.0, inf]"},
      {"KHR_materials_iridescence", "iridescenceThicknessMaximum", -100, "outside [0.0, inf]"},
      {"KHR_materials_sheen", "sheenRoughnessFactor", 1.5, "outside [0.0, 1.0]"},
      {"KHR_materials_sheen", "sheenRoughnessFactor", true, "not a number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.ext) + "." + c.field + " = " + c.value.dump());
    auto r = load_material([&](MaterialBuilder& m) { m.extension(c.ext, {{c.field, c.value}}); });
    expect_rejected(r, kM + c.ext + "/" + c.field, c.field, c.rule);
  }
}

TEST(MaterialExtensions, RejectsColourArraysOutOfRangeOrWrongArityAtTheElement) {
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"attenuationColor", {0.5, 1.5, 0.5}}});
  });
  expect_rejected(r, kM + "KHR_materials_volume/attenuationColor/1", "attenuationColor[1]",
                  "outside [0.0, 1.0]");
  auto r2 = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"attenuationColor", {0.5, 0.5}}});
  });
  expect_rejected(r2, kM + "KHR_materials_volume/attenuationColor", "attenuationColor",
                  "exactly 3");
  auto r3 = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_sheen", {{"sheenColorFactor", {0, 0, -0.1}}});
  });
  expect_rejected(r3, kM + "KHR_materials_sheen/sheenColorFactor/2", "sheenColorFactor[2]",
                  "outside [0.0, 1.0]");
  auto r4 = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_sheen", {{"sheenColorFactor", {1, 1, 1, 1}}});
  });
  expect_rejected(r4, kM + "KHR_materials_sheen/sheenColorFactor", "sheenColorFactor", "exactly 3");
}

TEST(MaterialExtensions, RejectsBadTextureInfosInExtensions) {
  const std::pair<const char*, const char*> slots[] = {
      {"KHR_materials_transmission", "transmissionTexture"},
      {"KHR_materials_volume", "thicknessTexture"},
      {"KHR_materials_clearcoat", "clearcoatTexture"},
      {"KHR_materials_clearcoat", "clearcoatRoughnessTexture"},
      {"KHR_materials_clearcoat", "clearcoatNormalTexture"},
      {"KHR_materials_iridescence", "iridescenceTexture"},
      {"KHR_materials_iridescence", "iridescenceThicknessTexture"},
      {"KHR_materials_sheen", "sheenColorTexture"},
      {"KHR_materials_sheen", "sheenRoughnessTexture"},
  };
  for (const auto& [ext, key] : slots) {
    SCOPED_TRACE(std::string(ext) + "." + key);
    auto r = load_material([&](MaterialBuilder& m) { m.extension(ext, {{key, {{"index", 5}}}}); });
    expect_rejected(r, kM + ext + "/" + key + "/index", "index", "names no texture");
    auto r2 = load_material([&](MaterialBuilder& m) {
      m.extension(ext, {{key, {{"texCoord", 0}}}});
    });
    expect_rejected(r2, kM + ext + "/" + key + "/index", "index", "required");
    auto r3 = load_material([&](MaterialBuilder& m) { m.extension(ext, {{key, 0}}); });
    expect_rejected(r3, kM + ext + "/" + key, key, "not an object");
  }
  auto r = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_clearcoat",
                {{"clearcoatNormalTexture", {{"index", 0}, {"scale", "2"}}}});
  });
  expect_rejected(r, kM + "KHR_materials_clearcoat/clearcoatNormalTexture/scale", "scale",
                  "not a number");
}

// ---- KHR_texture_transform -------------------------------------------------------------------

TEST(MaterialExtensions, ReadsTextureTransformOnEveryTextureInfo) {
  const Json transform = {
      {"offset", {0.25, -1.5}}, {"rotation", 1.5707963}, {"scale", {2, -0.5}}, {"texCoord", 1}};
  auto with = [&](Json info) {
    info["extensions"]["KHR_texture_transform"] = transform;
    return info;
  };
  auto r = load_material([&](MaterialBuilder& m) {
    m.set("/pbrMetallicRoughness/baseColorTexture", with({{"index", 0}}))
        .set("/normalTexture", with({{"index", 0}, {"scale", 0.5}}))
        .extension("KHR_materials_clearcoat", {{"clearcoatNormalTexture", with({{"index", 0}})}})
        .extension("KHR_materials_sheen",
                   {{"sheenRoughnessTexture", with({{"index", 0}, {"texCoord", 3}})}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  for (TextureSlot s : {TextureSlot::BaseColor, TextureSlot::Normal, TextureSlot::ClearcoatNormal,
                        TextureSlot::SheenRoughness}) {
    SCOPED_TRACE(api::texture_slot_name(s));
    const api::TextureTransform& t = m.texture(s).transform;
    EXPECT_TRUE(t.present);
    EXPECT_EQ(t.offset, (std::array<float, 2>{0.25f, -1.5f}));
    EXPECT_FLOAT_EQ(t.rotation, 1.5707963f);
    EXPECT_EQ(t.scale, (std::array<float, 2>{2.0f, -0.5f}));
    EXPECT_EQ(t.tex_coord, 1);
  }
  // The textureInfo's own texCoord is kept; the transform's texCoord is the override.
  EXPECT_EQ(m.texture(TextureSlot::SheenRoughness).tex_coord, 3);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Normal).scale, 0.5f);
  // Untransformed slots stay identity.
  EXPECT_FALSE(m.texture(TextureSlot::Emissive).transform.present);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0].code;
}

TEST(MaterialExtensions, TextureTransformDefaultsAreIdentity) {
  auto r = load_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture",
          {{"index", 0}, {"extensions", {{"KHR_texture_transform", Json::object()}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::TextureTransform& t = material_of(r).texture(TextureSlot::Emissive).transform;
  EXPECT_TRUE(t.present);
  EXPECT_EQ(t.offset, (std::array<float, 2>{0, 0}));
  EXPECT_EQ(t.rotation, 0.0f);
  EXPECT_EQ(t.scale, (std::array<float, 2>{1, 1}));
  EXPECT_EQ(t.tex_coord, -1);
}

TEST(MaterialExtensions, RejectsBadTextureTransforms) {
  const std::string p = "/materials/1/emissiveTexture/extensions/KHR_texture_transform";
  auto load_tt = [](Json tt) {
    return load_material([&](MaterialBuilder& m) {
      m.set("/emissiveTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", tt}}}});
    });
  };
  expect_rejected(load_tt({{"offset", {1}}}), p + "/offset", "offset", "exactly 2");
  expect_rejected(load_tt({{"offset", {0, "1"}}}), p + "/offset/1", "offset[1]", "not a number");
  expect_rejected(load_tt({{"scale", {1, 1, 1}}}), p + "/scale", "scale", "exactly 2");
  expect_rejected(load_tt({{"scale", {1e300, 1}}}), p + "/scale/0", "scale[0]",
                  "does not fit a float");
  expect_rejected(load_tt({{"rotation", "0.5"}}), p + "/rotation", "rotation", "not a number");
  expect_rejected(load_tt({{"texCoord", -1}}), p + "/texCoord", "texCoord", "negative");
  expect_rejected(load_tt({{"texCoord", 1.5}}), p + "/texCoord", "texCoord", "not an integer");
  expect_rejected(load_tt(Json::array()), p, "KHR_texture_transform", "not an object");
  auto r = load_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture", {{"index", 0}, {"extensions", 1}});
  });
  expect_rejected(r, "/materials/1/emissiveTexture/extensions", "extensions", "not an object");
}

TEST(MaterialExtensions, OtherTextureInfoExtensionsAreWarnedNotRendered) {
  auto r = load_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture",
          {{"index", 0}, {"extensions", {{"VENDOR_uv_magic", Json::object()}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const auto* w = find_warning(material_of(r).warnings, "extension_not_rendered");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/emissiveTexture/extensions/VENDOR_uv_magic");
}

// ---- samplers --------------------------------------------------------------------------------

TEST(MaterialExtensions, ReadsSamplersAndDefaults) {
  GltfBuilder b;
  const int s0 = b.sampler(Json::object());
  const int s1 = b.sampler({{"magFilter", 9728},
                            {"minFilter", 9984},
                            {"wrapS", 33071},
                            {"wrapT", 33648},
                            {"name", "n"}});
  const int s2 = b.sampler({{"minFilter", 9729.0}});  // an integral float is an integer
  const int img = b.image_embedded(test::make_png(2, 2));
  b.material().base_color_texture(b.texture(img, s1));
  b.texture(img);
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->samplers.size(), 3u);
  const api::SamplerSpec& d = r->samplers[static_cast<std::size_t>(s0)];
  EXPECT_EQ(d.mag_filter, 9729);
  EXPECT_EQ(d.min_filter, 9987);
  EXPECT_EQ(d.wrap_s, 10497);
  EXPECT_EQ(d.wrap_t, 10497);
  const api::SamplerSpec& n = r->samplers[static_cast<std::size_t>(s1)];
  EXPECT_EQ(n.mag_filter, api::SamplerSpec::kNearest);
  EXPECT_EQ(n.min_filter, api::SamplerSpec::kNearestMipmapNearest);
  EXPECT_EQ(n.wrap_s, api::SamplerSpec::kClampToEdge);
  EXPECT_EQ(n.wrap_t, api::SamplerSpec::kMirroredRepeat);
  EXPECT_EQ(r->samplers[static_cast<std::size_t>(s2)].min_filter, api::SamplerSpec::kLinear);
  EXPECT_EQ(r->textures[0].sampler, s1);
  EXPECT_EQ(r->textures[1].sampler, -1);  // the default SamplerSpec{}
}

TEST(MaterialExtensions, RejectsSamplerValuesOutsideTheGltfEnums) {
  const std::pair<const char*, Json> cases[] = {
      {"magFilter", 9984},  // a mipmap filter is not a magnification filter
      {"magFilter", 0},    {"minFilter", 9730}, {"minFilter", "9729"},
      {"wrapS", 10496},    {"wrapT", -1},       {"wrapT", 33071.5},
  };
  for (const auto& [key, value] : cases) {
    SCOPED_TRACE(std::string(key) + " = " + value.dump());
    GltfBuilder b;
    b.material();
    b.sampler(Json::object());
    b.sampler({{key, value}});
    auto r = load(b.upload_gltf());
    expect_rejected(r, std::string("/samplers/1/") + key, key, "is not one of");
  }
  GltfBuilder b;
  b.material();
  b.patch("/samplers", Json::array({1}));
  auto r = load(b.upload_gltf());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/samplers/0");
}

// ---- extensionsRequired policy ---------------------------------------------------------------

TEST(MaterialExtensions, RequiredExtensionsOnlyAboutMeshesLightsAnimationOrMetadataWarn) {
  for (const char* ext :
       {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization",
        "EXT_mesh_gpu_instancing", "KHR_lights_punctual", "KHR_materials_variants",
        "KHR_animation_pointer", "KHR_xmp_json_ld", "KHR_xmp"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material("m").base_color(0.5, 0.5, 0.5, 1);
    b.require_extension(ext);
    auto r = load(b.upload_gltf());
    ASSERT_TRUE(r.ok()) << r.error().detail;
    ASSERT_EQ(r->warnings.size(), 1u);
    const api::Warning& w = r->warnings[0];
    EXPECT_EQ(w.code, "required_extension_ignored");
    EXPECT_EQ(w.pointer, "/extensionsRequired/0");
    EXPECT_NE(w.detail.find(ext), std::string::npos) << w.detail;
    EXPECT_NE(w.detail.find("swatch"), std::string::npos) << w.detail;  // says why
  }
}

TEST(MaterialExtensions, DracoRequiredStillYieldsSwatchesAndAnisotropyRequiredIsRefused) {
  GltfBuilder draco;
  draco.material("m");
  draco.require_extension("KHR_draco_mesh_compression");
  draco.mesh_with_external_buffer("mesh.bin", 36);  // the compressed mesh, not uploaded
  auto r = load(draco.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.size(), 1u);
  const auto* w = find_warning(r->warnings, "required_extension_ignored");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->detail.find("mesh"), std::string::npos) << w->detail;

  GltfBuilder aniso;
  aniso.material().extension("KHR_materials_anisotropy", {{"anisotropyStrength", 0.5}});
  aniso.require_extension("KHR_materials_anisotropy");
  auto r2 = load(aniso.upload_gltf());
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().code, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(api::http_status(r2.error().code), 422);
  EXPECT_EQ(r2.error().pointer, "/extensionsRequired/0");
  EXPECT_NE(r2.error().detail.find("KHR_materials_anisotropy"), std::string::npos);
}

TEST(MaterialExtensions, UsedButNotRequiredIgnorableExtensionsAreSilent) {
  GltfBuilder b;
  b.material();
  b.use_extension("KHR_lights_punctual").use_extension("KHR_xmp_json_ld");
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());
}

// ---- spec-conflict warnings ------------------------------------------------------------------

TEST(MaterialExtensions, VolumeWithoutTransmissionWarns) {
  auto opaque = load_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"thicknessFactor", 1.0}});
  });
  ASSERT_TRUE(opaque.ok()) << opaque.error().detail;
  const auto* w = find_warning(material_of(opaque).warnings, "volume_without_transmission");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->pointer.find("KHR_materials_volume"), std::string::npos) << w->pointer;
  auto glass = load_material([](MaterialBuilder& m) {
    m.transmission(1).extension("KHR_materials_volume", {{"thicknessFactor", 1.0}});
  });
  ASSERT_TRUE(glass.ok()) << glass.error().detail;
  EXPECT_EQ(find_warning(material_of(glass).warnings, "volume_without_transmission"), nullptr);
}

TEST(MaterialExtensions, DispersionWithoutVolumeWarnsAndIsIgnored) {
  auto r = load_material([](MaterialBuilder& m) {
    m.transmission(1).extension("KHR_materials_dispersion", {{"dispersion", 0.5}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_EQ(m.dispersion, 0.0f);
  const auto* w = find_warning(m.warnings, "dispersion_without_volume");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, kM + "KHR_materials_dispersion");
  EXPECT_NE(w->detail.find("0.5"), std::string::npos) << w->detail;
  EXPECT_NE(w->detail.find("KHR_materials_volume"), std::string::npos) << w->detail;
  EXPECT_EQ(m.warnings.size(), 1u);
}

TEST(MaterialExtensions, IorZeroOnAVolumeWarnsButThinWalledDoesNot) {
  auto r = load_material([](MaterialBuilder& m) {
    m.ior(0).transmission(1).extension("KHR_materials_volume", {{"thicknessFactor", 1}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(material_of(r).ior, 0.0);
  const auto* w = find_warning(material_of(r).warnings, "ior_zero_with_volume");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, kM + "KHR_materials_ior");

  // thicknessFactor 0: thin-walled, not volumetric.
  auto thin = load_material([](MaterialBuilder& m) {
    m.ior(0).transmission(1).extension("KHR_materials_volume", Json::object());
  });
  ASSERT_TRUE(thin.ok()) << thin.error().detail;
  EXPECT_TRUE(material_of(thin).warnings.empty());
}

TEST(MaterialExtensions, IorAndDispersionWithUnlitOrSpecGlossWarn) {
  auto r = load_material([](MaterialBuilder& m) {
    m.unlit()
        .ior(1.4)
        .extension("KHR_materials_volume", {{"thicknessFactor", 1}})
        .extension("KHR_materials_dispersion", {{"dispersion", 0.1}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_NE(find_warning(material_of(r).warnings, "ior_with_unlit"), nullptr);
  EXPECT_NE(find_warning(material_of(r).warnings, "dispersion_with_unlit"), nullptr);

  auto r2 = load_material([](MaterialBuilder& m) {
    m.spec_gloss().ior(1.4).extension("KHR_materials_dispersion", {{"dispersion", 0.1}});
  });
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_NE(find_warning(material_of(r2).warnings, "ior_with_spec_gloss"), nullptr);
  EXPECT_NE(find_warning(material_of(r2).warnings, "dispersion_with_spec_gloss"), nullptr);
  EXPECT_NE(find_warning(material_of(r2).warnings, "dispersion_without_volume"), nullptr);
}

// ---- dropped textures ------------------------------------------------------------------------

TEST(MaterialExtensions, TextureWhoseImageIsNotUploadedIsDroppedWithTextureMissing) {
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

TEST(MaterialExtensions, TextureWithoutSourceOrUndecodableImageIsDropped) {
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

TEST(MaterialExtensions, DropUnavailableTexturesIsIdempotentAndCanBeRerun) {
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

// ---- warnings reach the swatches (what strict=true refuses) ----------------------------------

TEST(MaterialExtensions, MaterialWarningsFlowIntoEverySwatchOfThePlan) {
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

}  // namespace
