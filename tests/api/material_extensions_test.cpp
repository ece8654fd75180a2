// The material extensions the renderer draws (transmission, volume, dispersion, clearcoat,
// iridescence, sheen; api/material_reader.cpp): every value read as the extension's schema says,
// every default applied when a field is absent, every forbidden value refused at its pointer.
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

struct Bad {
  const char* ext;
  const char* field;
  Json value;
  const char* rule;
};

// ---- defaults
// -------------------------------------------------------------------------------------

TEST(MaterialExtensions, DefaultsWithoutAnyExtension) {
  auto r = load_textured_material([](MaterialBuilder&) {});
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
  auto r = load_textured_material([](MaterialBuilder& m) {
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

// ---- each extension read
// --------------------------------------------------------------------------

TEST(MaterialExtensions, ReadsTransmission) {
  auto r = load_textured_material([](MaterialBuilder& m) {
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
  auto r = load_textured_material([](MaterialBuilder& m) {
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
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.transmission(1)
        .extension("KHR_materials_volume", {{"thicknessFactor", 1}})
        .extension("KHR_materials_dispersion", {{"dispersion", 2.04}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FLOAT_EQ(material_of(r).dispersion, 2.04f);  // > 1 is valid (exaggerated)
  EXPECT_TRUE(material_of(r).warnings.empty());
}

TEST(MaterialExtensions, ReadsClearcoat) {
  auto r = load_textured_material([](MaterialBuilder& m) {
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
  auto r = load_textured_material([](MaterialBuilder& m) {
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
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_iridescence",
                {{"iridescenceThicknessMinimum", 500}, {"iridescenceThicknessMaximum", 100}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(material_of(r).iridescence_thickness_min, 500.0f);
  EXPECT_EQ(material_of(r).iridescence_thickness_max, 100.0f);
}

TEST(MaterialExtensions, ReadsSheen) {
  auto r = load_textured_material([](MaterialBuilder& m) {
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

TEST(MaterialExtensions, ReadsAnisotropy) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_anisotropy",
                {{"anisotropyStrength", 0.6},
                 {"anisotropyRotation", -7.5},
                 {"anisotropyTexture", {{"index", 0}, {"texCoord", 1}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_FLOAT_EQ(m.anisotropy_strength, 0.6f);
  EXPECT_FLOAT_EQ(m.anisotropy_rotation, -7.5f);  // any finite angle: no bounds in the schema
  EXPECT_EQ(m.texture(TextureSlot::Anisotropy).texture, 0);
  EXPECT_EQ(m.texture(TextureSlot::Anisotropy).tex_coord, 1);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0].code;  // drawn: no extension_not_rendered
  EXPECT_EQ(api::slot_pointer(0, TextureSlot::Anisotropy),
            "/materials/0/extensions/KHR_materials_anisotropy/anisotropyTexture");
}

TEST(MaterialExtensions, AnisotropyDefaultsToNone) {
  auto r = load_textured_material(
      [](MaterialBuilder& m) { m.extension("KHR_materials_anisotropy", Json::object()); });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(material_of(r).anisotropy_strength, 0.0f);
  EXPECT_EQ(material_of(r).anisotropy_rotation, 0.0f);
  EXPECT_FALSE(material_of(r).texture(TextureSlot::Anisotropy).present());
}

TEST(MaterialExtensions, TransmissionOnAMetalIsValidWithoutWarning) {
  auto r = load_textured_material([](MaterialBuilder& m) { m.metallic(1).transmission(1); });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_FLOAT_EQ(material_of(r).transmission, 1.0f);
  EXPECT_TRUE(material_of(r).warnings.empty());
}

// ---- each rejection names its pointer and rule
// ----------------------------------------------------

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
      {"KHR_materials_anisotropy", "anisotropyStrength", 1.01, "outside [0.0, 1.0]"},
      {"KHR_materials_anisotropy", "anisotropyStrength", -0.5, "outside [0.0, 1.0]"},
      {"KHR_materials_anisotropy", "anisotropyStrength", "0.5", "not a number"},
      {"KHR_materials_anisotropy", "anisotropyRotation", 1e300, "does not fit a float"},
      {"KHR_materials_anisotropy", "anisotropyRotation", -1e300, "does not fit a float"},
      {"KHR_materials_anisotropy", "anisotropyRotation", nullptr, "not a number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.ext) + "." + c.field + " = " + c.value.dump());
    auto r = load_textured_material([&](MaterialBuilder& m) {
      m.extension(c.ext, {{c.field, c.value}});
    });
    expect_rejected(r, kM + c.ext + "/" + c.field, c.field, c.rule);
  }
}

TEST(MaterialExtensions, RejectsColourArraysOutOfRangeOrWrongArityAtTheElement) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"attenuationColor", {0.5, 1.5, 0.5}}});
  });
  expect_rejected(r, kM + "KHR_materials_volume/attenuationColor/1", "attenuationColor[1]",
                  "outside [0.0, 1.0]");
  auto r2 = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"attenuationColor", {0.5, 0.5}}});
  });
  expect_rejected(r2, kM + "KHR_materials_volume/attenuationColor", "attenuationColor",
                  "exactly 3");
  auto r3 = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_sheen", {{"sheenColorFactor", {0, 0, -0.1}}});
  });
  expect_rejected(r3, kM + "KHR_materials_sheen/sheenColorFactor/2", "sheenColorFactor[2]",
                  "outside [0.0, 1.0]");
  auto r4 = load_textured_material([](MaterialBuilder& m) {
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
      {"KHR_materials_anisotropy", "anisotropyTexture"},
  };
  for (const auto& slot : slots) {
    const auto& [ext, key] = slot;  // clang 14 cannot capture structured bindings in lambdas
    SCOPED_TRACE(std::string(ext) + "." + key);
    auto r = load_textured_material([&](MaterialBuilder& m) {
      m.extension(slot.first, {{slot.second, {{"index", 5}}}});
    });
    expect_rejected(r, kM + ext + "/" + key + "/index", "index", "names no texture");
    auto r2 = load_textured_material([&](MaterialBuilder& m) {
      m.extension(slot.first, {{slot.second, {{"texCoord", 0}}}});
    });
    expect_rejected(r2, kM + ext + "/" + key + "/index", "index", "required");
    auto r3 = load_textured_material([&](MaterialBuilder& m) {
      m.extension(slot.first, {{slot.second, 0}});
    });
    expect_rejected(r3, kM + ext + "/" + key, key, "not an object");
  }
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_clearcoat",
                {{"clearcoatNormalTexture", {{"index", 0}, {"scale", "2"}}}});
  });
  expect_rejected(r, kM + "KHR_materials_clearcoat/clearcoatNormalTexture/scale", "scale",
                  "not a number");
}

}  // namespace
