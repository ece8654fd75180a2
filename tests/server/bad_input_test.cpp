// Issue "Numerical stability at the extremes", section Bad input, through the API: table-driven
// HTTP requests against the real server with the real renderer.
//   BadInput/BadInputRejected.*  every invalid value is a problem+json (422, or 400 for syntax)
//                                whose detail names the field, quotes the value and states the
//                                rule, with `field` (query) or `pointer` (glTF) set.
//   BadInput/BadInputAccepted.*  every valid extreme is a 200 EXR whose every value is finite
//                                and >= 0.
// Each row prints a one-line summary. Swatches are 16 px except the one 2048 px case.
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using swatchd::e2e::json;
using swatchd::e2e::RealServer;
using swatchd::test::GltfBuilder;
using swatchd::test::Json;
using swatchd::test::MaterialBuilder;

using Mutation = std::function<void(MaterialBuilder&)>;

// The upload of every row: one plain dielectric, material 0, which the row's mutation edits.
std::string document(const Mutation& mutate) {
  GltfBuilder b;
  MaterialBuilder& m = b.material("probe");
  m.base_color(0.8, 0.8, 0.8).metallic(0).roughness(0.5);
  if (mutate) mutate(m);
  return b.gltf_json();
}

// The row's query, with size=16 unless the row sets a size.
std::string target(const std::string& query) {
  std::string q = query;
  if (q.find("size=") == std::string::npos) q += (q.empty() ? "" : "&") + std::string("size=16");
  return "/v1/swatches?" + q;
}

std::string shorten(const std::string& s, std::size_t n = 60) {
  return s.size() > n ? s.substr(0, n) + "...(" + std::to_string(s.size()) + " bytes)" : s;
}

std::string repeat_list(const std::string& item, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += (i ? "," : "") + item;
  return out;
}

// ---- rejected ------------------------------------------------------------------------------

struct Rejected {
  std::string name;
  std::string query;
  Mutation gltf;  // edit of material 0, or empty
  int status;
  std::string code;
  std::vector<std::string> detail_has;  // field name, quoted value, rule
  std::string field;                    // expected `field` (query options), "" = none expected
  std::string pointer;                  // expected `pointer` (glTF fields), "" = none expected
};
void PrintTo(const Rejected& r, std::ostream* os) {
  *os << r.name;
}

const std::string kRangeRule = "is outside [0.0, 1.0]";
const std::string kIorRule = "0 (the infinite-IOR mode)";
const std::string kSizeRule = "16 to 2048";
const std::string kPbr = "/materials/0/pbrMetallicRoughness/";
const std::string kExt = "/materials/0/extensions/";

std::vector<Rejected> rejected_rows() {
  return {
      // ior: numbers that parse but break the KHR_materials_ior rule (0 or finite >= 1).
      {"ior_0_5",
       "ior=0.5",
       {},
       422,
       "invalid_option",
       {"ior", "'0.5'", kIorRule, ">= 1"},
       "ior",
       ""},
      {"ior_minus_1", "ior=-1", {}, 422, "invalid_option", {"ior", "'-1'", kIorRule}, "ior", ""},
      {"ior_minus_zero",
       "ior=-0.0",
       {},
       422,
       "invalid_option",
       {"ior", "-0", "0 (the infinite-IOR"},
       "ior",
       ""},
      {"ior_0_999999",
       "ior=0.999999",
       {},
       422,
       "invalid_option",
       {"ior", "'0.999999'", kIorRule},
       "ior",
       ""},
      {"ior_bad_entry_in_list",
       "ior=1.5,0.5,2",
       {},
       422,
       "invalid_option",
       {"ior", "'0.5'", kIorRule},
       "ior",
       ""},
      {"ior_nan", "ior=NaN", {}, 422, "invalid_option", {"ior", "'NaN'", "finite"}, "ior", ""},
      {"ior_infinity",
       "ior=Infinity",
       {},
       422,
       "invalid_option",
       {"ior", "'Infinity'", "finite"},
       "ior",
       ""},
      {"ior_minus_infinity",
       "ior=-Infinity",
       {},
       422,
       "invalid_option",
       {"ior", "'-Infinity'", "finite"},
       "ior",
       ""},
      {"ior_1e400_overflows",
       "ior=1e400",
       {},
       422,
       "invalid_option",
       {"ior", "'1e400'", "infinity"},
       "ior",
       ""},
      {"ior_abc",
       "ior=abc",
       {},
       400,
       "malformed_option",
       {"ior", "'abc'", "not a number"},
       "ior",
       ""},
      {"ior_empty_list", "ior=", {}, 422, "invalid_option", {"ior", "empty"}, "ior", ""},
      {"ior_empty_entry", "ior=1.5,,2", {}, 400, "malformed_option", {"ior", "empty"}, "ior", ""},
      {"ior_65_values",
       "ior=" + repeat_list("1.5", 65),
       {},
       422,
       "limit_exceeded",
       {"ior", "65", "64"},
       "ior",
       ""},
      // 10,000 values need a request target of at least 19,999 bytes: cpp-httplib (0.11.4, as
      // built by Debian) refuses any request line over 8192 bytes with 414 before a handler runs,
      // so the ior limit above (65 values) is never reached; what is asserted is that the
      // refusal is still a problem+json. (Not in the openapi.yaml status list: see the report.)
      {"ior_10000_values",
       "ior=" + repeat_list("1", 10000),
       {},
       414,
       "uri_too_long",
       {"over 8192 bytes"},
       "",
       ""},
      // size: 16..2048 integers.
      {"size_0", "size=0", {}, 422, "invalid_option", {"size", "'0'", kSizeRule}, "size", ""},
      {"size_15", "size=15", {}, 422, "invalid_option", {"size", "'15'", kSizeRule}, "size", ""},
      {"size_2049",
       "size=2049",
       {},
       422,
       "invalid_option",
       {"size", "'2049'", kSizeRule},
       "size",
       ""},
      {"size_minus_1",
       "size=-1",
       {},
       422,
       "invalid_option",
       {"size", "'-1'", kSizeRule},
       "size",
       ""},
      {"size_1_5",
       "size=1.5",
       {},
       400,
       "malformed_option",
       {"size", "'1.5'", "integer"},
       "size",
       ""},
      // glTF factors: rejected, never clamped, with the JSON pointer of the field.
      {"gltf_roughness_minus_0_1",
       "ior=1.5",
       [](MaterialBuilder& m) { m.roughness(-0.1); },
       422,
       "invalid_gltf",
       {"roughnessFactor", "-0.1", kRangeRule},
       "",
       kPbr + "roughnessFactor"},
      {"gltf_roughness_1_1",
       "ior=1.5",
       [](MaterialBuilder& m) { m.roughness(1.1); },
       422,
       "invalid_gltf",
       {"roughnessFactor", "1.1", kRangeRule},
       "",
       kPbr + "roughnessFactor"},
      {"gltf_metallic_2",
       "ior=1.5",
       [](MaterialBuilder& m) { m.metallic(2); },
       422,
       "invalid_gltf",
       {"metallicFactor", "= 2", kRangeRule},
       "",
       kPbr + "metallicFactor"},
      {"gltf_base_color_3_components",
       "ior=1.5",
       [](MaterialBuilder& m) {
         m.set("/pbrMetallicRoughness/baseColorFactor", Json::array({1, 0, 0}));
       },
       422,
       "invalid_gltf",
       {"baseColorFactor", "[1,0,0]", "exactly 4"},
       "",
       kPbr + "baseColorFactor"},
      {"gltf_emissive_negative",
       "ior=1.5",
       [](MaterialBuilder& m) { m.emissive(0.5, -0.25, 0); },
       422,
       "invalid_gltf",
       {"emissiveFactor[1]", "-0.25", kRangeRule},
       "",
       "/materials/0/emissiveFactor/1"},
      {"gltf_khr_ior_0_5",
       "ior=material",
       [](MaterialBuilder& m) { m.ior(0.5); },
       422,
       "invalid_gltf",
       {"ior", "0.5", "KHR_materials_ior", ">= 1"},
       "",
       kExt + "KHR_materials_ior/ior"},
      {"gltf_khr_ior_0_5_with_query_ior",
       "ior=1.5",
       [](MaterialBuilder& m) { m.ior(0.5); },
       422,
       "invalid_gltf",
       {"ior", "0.5", ">= 1"},
       "",
       kExt + "KHR_materials_ior/ior"},
      {"gltf_specular_1_5",
       "ior=1.5",
       [](MaterialBuilder& m) { m.specular(1.5); },
       422,
       "invalid_gltf",
       {"specularFactor", "1.5", kRangeRule},
       "",
       kExt + "KHR_materials_specular/specularFactor"},
      {"gltf_specular_color_1e300",
       "ior=1.5",
       [](MaterialBuilder& m) { m.specular_color(1, 1e300, 1); },
       422,
       "invalid_gltf",
       {"specularColorFactor[1]", "1e+300", "float"},
       "",
       kExt + "KHR_materials_specular/specularColorFactor/1"},
      {"gltf_emissive_strength_minus_1",
       "ior=1.5",
       [](MaterialBuilder& m) { m.emissive(1, 1, 1).emissive_strength(-1); },
       422,
       "invalid_gltf",
       {"emissiveStrength", "-1", "is outside [0.0, inf]"},
       "",
       kExt + "KHR_materials_emissive_strength/emissiveStrength"},
      {"gltf_roughness_string",
       "ior=1.5",
       [](MaterialBuilder& m) { m.set("/pbrMetallicRoughness/roughnessFactor", "0.5"); },
       422,
       "invalid_gltf",
       {"roughnessFactor", "\"0.5\"", "not a number"},
       "",
       kPbr + "roughnessFactor"},
  };
}

class BadInputRejected : public ::testing::TestWithParam<Rejected> {};

TEST_P(BadInputRejected, IsAProblemNamingFieldValueAndRule) {
  const Rejected& row = GetParam();
  RealServer s;
  const std::string path = target(row.query);
  auto res = s.client()->Post(path, document(row.gltf), "model/gltf+json");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  const json p = swatchd::e2e::problem_of(res);
  const std::string detail = p.value("detail", "");
  std::printf("[BadInput] %-34s %d %-17s field=%-5s pointer=%s\n%47s detail: %s\n",
              row.name.c_str(), res->status, p.value("code", "").c_str(),
              p.value("field", "-").c_str(), p.value("pointer", "-").c_str(), "", detail.c_str());
  EXPECT_EQ(res->status, row.status) << res->body;
  EXPECT_EQ(p.value("code", ""), row.code) << res->body;
  // Protocol-level answers without an api::ErrorCode are "about:blank" (server/problem.hpp).
  EXPECT_EQ(p.value("type", ""),
            row.status == 414 ? "about:blank" : "https://swatchd.dev/problems/" + row.code);
  for (const auto& want : row.detail_has)
    EXPECT_NE(detail.find(want), std::string::npos)
        << "detail lacks \"" << want << "\": " << detail;
  EXPECT_EQ(p.value("field", ""), row.field) << res->body;
  EXPECT_EQ(p.value("pointer", ""), row.pointer) << res->body;
  EXPECT_LE(detail.size(), 400u) << "the detail must not echo a long value back";
}

INSTANTIATE_TEST_SUITE_P(BadInput, BadInputRejected, ::testing::ValuesIn(rejected_rows()),
                         [](const auto& info) { return info.param.name; });

// ---- accepted extremes --------------------------------------------------------------------------

struct Accepted {
  std::string name;
  std::string query;  // format=exr is added
  Mutation gltf;
  int size;  // expected swatch edge (the sheet is one swatch)
};
void PrintTo(const Accepted& r, std::ostream* os) {
  *os << r.name;
}

std::vector<Accepted> accepted_rows() {
  return {
      {"ior_0_infinite_mode", "ior=0", {}, 16},
      {"ior_1", "ior=1", {}, 16},
      {"ior_1_0000001", "ior=1.0000001", {}, 16},
      {"ior_1e30", "ior=1e30", {}, 16},
      {"ior_dbl_max", "ior=1.7976931348623157e308", {}, 16},
      {"ior_dbl_max_metal", "ior=1.7976931348623157e308", [](MaterialBuilder& m) { m.metallic(1); },
       16},
      {"gltf_khr_ior_0", "ior=material", [](MaterialBuilder& m) { m.ior(0); }, 16},
      {"gltf_khr_ior_1", "ior=material", [](MaterialBuilder& m) { m.ior(1); }, 16},
      {"size_16", "size=16&ior=1.5", {}, 16},
      {"size_2048", "size=2048&ior=1.5", {}, 2048},
      {"roughness_0", "ior=1.5", [](MaterialBuilder& m) { m.roughness(0); }, 16},
      {"roughness_1", "ior=1.5", [](MaterialBuilder& m) { m.roughness(1); }, 16},
      {"metal_roughness_0", "ior=1.5", [](MaterialBuilder& m) { m.metallic(1).roughness(0); }, 16},
      {"metal_roughness_1", "ior=1.5", [](MaterialBuilder& m) { m.metallic(1).roughness(1); }, 16},
      {"specular_color_1000", "ior=1.5",
       [](MaterialBuilder& m) { m.specular_color(1000, 1000, 1000); }, 16},
      {"specular_color_1000_ior_0", "ior=0",
       [](MaterialBuilder& m) { m.specular_color(1000, 1000, 1000); }, 16},
      {"emissive_strength_1e4", "ior=1.5",
       [](MaterialBuilder& m) { m.emissive(1, 1, 1).emissive_strength(1e4); }, 16},
      {"all_extremes_in_white_furnace",
       "ior=0,1,1.0000001,1e30,1.7976931348623157e308&environment=white&background=transparent",
       [](MaterialBuilder& m) { m.roughness(0); }, 16},
  };
}

class BadInputAccepted : public ::testing::TestWithParam<Accepted> {};

TEST_P(BadInputAccepted, Is200WithAFiniteNonNegativeExr) {
  const Accepted& row = GetParam();
  RealServer s;
  const std::string path = target(row.query + "&format=exr");
  auto res = s.client()->Post(path, document(row.gltf), "model/gltf+json");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  if (res->status != 200) {
    std::printf("[BadInput] %-34s %d %s\n", row.name.c_str(), res->status,
                shorten(res->body, 300).c_str());
    FAIL() << res->status << " " << res->body;
  }
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/x-exr");
  auto img = swatchd::e2e::decode(res->body);
  ASSERT_TRUE(img);
  const int columns = std::atoi(res->get_header_value("Swatch-Grid-Columns").c_str());
  EXPECT_EQ(img->width, row.size * columns);
  EXPECT_EQ(img->height, row.size);
  ASSERT_EQ(img->pixels.size(), std::size_t(img->width) * img->height * img->channels);
  std::size_t bad = 0;
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float v : img->pixels) {
    if (!std::isfinite(v) || v < 0) {
      if (bad++ < 3) ADD_FAILURE() << "value " << v << " is not finite and >= 0";
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_EQ(bad, 0u);
  const int cx = row.size / 2;
  std::printf("[BadInput] %-34s 200 %dx%dx%d min %g max %g centre %.5g  iors %s  warnings: %s\n",
              row.name.c_str(), img->width, img->height, img->channels, lo, hi,
              swatchd::e2e::px(*img, cx, cx, 0), res->get_header_value("Swatch-Iors").c_str(),
              res->get_header_value("Swatch-Warnings").c_str());
}

INSTANTIATE_TEST_SUITE_P(BadInput, BadInputAccepted, ::testing::ValuesIn(accepted_rows()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
