// Helpers shared by the upload reader's tests (tests/api/*_test.cpp): load an upload with the
// default limits, build one from text or GLB bytes, find a warning, and load a material built
// in code next to a plain one.
#pragma once

#include <array>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/support/gltf_fixtures.hpp"

#define EXPECT_ERROR(result, expected_code)                                                   \
  do {                                                                                        \
    ASSERT_FALSE((result).ok()) << "expected " << swatchd::api::code_name(expected_code);     \
    EXPECT_EQ((result).error().code, (expected_code))                                         \
        << swatchd::api::code_name((result).error().code) << ": " << (result).error().detail; \
  } while (0)

namespace swatchd::upload_test {

using api::ErrorCode;
using api::TextureSlot;
using test::GltfBuilder;
using test::Json;
using test::MaterialBuilder;

inline api::Limits limits() {
  return api::Limits{};
}

inline api::Expected<api::Asset> load(const api::Upload& up) {
  return api::load_gltf(up, limits());
}

inline api::Upload gltf_text(std::string text) {
  api::Upload up;
  up.kind = api::Upload::Kind::GltfJson;
  up.document = std::move(text);
  return up;
}

inline api::Upload glb_bytes(std::string bytes) {
  api::Upload up;
  up.kind = api::Upload::Kind::Glb;
  up.document = std::move(bytes);
  return up;
}

inline const api::Warning* find_warning(const api::Warnings& warnings, const std::string& code) {
  for (const auto& w : warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

inline bool has_warning(const api::Warnings& warnings, const std::string& code) {
  return find_warning(warnings, code) != nullptr;
}

// Material 1 of a two-material .gltf (material 0 is "ok"), no textures.
inline api::Expected<api::Asset> load_material(const std::function<void(MaterialBuilder&)>& fn) {
  GltfBuilder b;
  b.material("ok");
  fn(b.material("under test"));
  return load(b.upload_gltf());
}

// Material 1 of a two-material GLB (material 0 is plain) with one embedded PNG texture (0).
inline api::Expected<api::Asset> load_textured_material(
    const std::function<void(MaterialBuilder&)>& fn) {
  GltfBuilder b;
  b.texture(b.image_embedded(test::make_png(2, 2)));
  b.material("plain");
  fn(b.material("under test"));
  return load(b.upload_glb());
}

// The extensions object of material 1 (the one under test), as a pointer prefix.
inline const std::string kM = "/materials/1/extensions/";

inline const api::Material& material_of(const api::Expected<api::Asset>& r) {
  return r->materials.at(1);
}

// An InvalidGltf error at `pointer` whose detail names `field` and holds `text` (the value or
// the rule).
inline void expect_invalid_field(const api::Expected<api::Asset>& r, const std::string& pointer,
                                 const std::string& field, const std::string& text) {
  ASSERT_FALSE(r.ok()) << "expected a rejection at " << pointer;
  EXPECT_EQ(r.error().code, ErrorCode::InvalidGltf) << r.error().detail;
  EXPECT_EQ(r.error().pointer, pointer) << r.error().detail;
  EXPECT_NE(r.error().detail.find(field), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find(text), std::string::npos) << r.error().detail;
}
inline void expect_rejected(const api::Expected<api::Asset>& r, const std::string& pointer,
                            const std::string& field, const std::string& rule) {
  expect_invalid_field(r, pointer, field, rule);
}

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

}  // namespace swatchd::upload_test
