#include <gtest/gtest.h>

#include <cmath>

#include "api/options.hpp"

namespace swatchd::api {
namespace {

Expected<SwatchOptions> parse(Params p) {
  return parse_options(p, Limits{});
}

void expect_error(Params p, ErrorCode code, const std::string& field, const std::string& text) {
  auto r = parse(p);
  ASSERT_FALSE(r.ok()) << p[0].first << "=" << p[0].second;
  EXPECT_EQ(r.error().code, code) << r.error().detail;
  EXPECT_EQ(r.error().field, field);
  EXPECT_NE(r.error().detail.find(text), std::string::npos) << r.error().detail;
}

}  // namespace

TEST(Options, DefaultsAreMaterialIorSize256StudioCheckerPbrNeutralPngSheetPhysical) {
  auto o = parse({});
  ASSERT_TRUE(o.ok());
  ASSERT_EQ(o->iors.size(), 1u);
  EXPECT_TRUE(o->iors[0].from_material);
  EXPECT_EQ(o->size, 256);
  EXPECT_EQ(o->environment, "studio");
  EXPECT_EQ(o->background.kind, Background::Kind::Checker);
  EXPECT_EQ(o->tonemap, Tonemap::PbrNeutral);
  EXPECT_EQ(o->format, Format::Png);
  EXPECT_EQ(o->layout, Layout::Sheet);
  EXPECT_EQ(o->model, Model::Physical);
}

TEST(Options, IorListKeepsOrderAndAcceptsZeroOneAndMaterial) {
  auto o = parse({{"ior", "1.0,1.33,0,material,1e30"}});
  ASSERT_TRUE(o.ok()) << o.error().detail;
  ASSERT_EQ(o->iors.size(), 5u);
  EXPECT_EQ(o->iors[0].value, 1.0);
  EXPECT_EQ(o->iors[1].value, 1.33);
  EXPECT_EQ(o->iors[2].value, 0.0);
  EXPECT_TRUE(o->iors[3].from_material);
  EXPECT_EQ(o->iors[4].value, 1e30);
}

TEST(Options, IorBelowOneQuotesTheKhrMaterialsIorRule) {
  for (const char* bad : {"0.5", "-1", "0.999999"})
    expect_error({{"ior", bad}}, ErrorCode::InvalidOption, "ior",
                 "KHR_materials_ior allows 0 (the infinite-IOR mode) or finite values >= 1");
  expect_error({{"ior", "-0.0"}}, ErrorCode::InvalidOption, "ior", "negative zero");
}

TEST(Options, NonFiniteAndOverflowingIorsAreRejected) {
  expect_error({{"ior", "NaN"}}, ErrorCode::InvalidOption, "ior", "not finite");
  expect_error({{"ior", "Infinity"}}, ErrorCode::InvalidOption, "ior", "not finite");
  expect_error({{"ior", "1e400"}}, ErrorCode::InvalidOption, "ior", "overflows");
  expect_error({{"ior", "abc"}}, ErrorCode::MalformedOption, "ior", "not a number");
  expect_error({{"ior", ""}}, ErrorCode::InvalidOption, "ior", "empty");
  expect_error({{"ior", "1.5,,2"}}, ErrorCode::MalformedOption, "ior", "empty value");
}

TEST(Options, TenThousandIorValuesHitTheLimit) {
  std::string many;
  for (int i = 0; i < 10000; ++i) many += (i ? ",1.5" : "1.5");
  expect_error({{"ior", many}}, ErrorCode::LimitExceeded, "ior", "at most 64");
}

TEST(Options, SizeIsAnIntegerFrom16To2048) {
  for (const char* bad : {"0", "15", "2049", "-1"})
    expect_error({{"size", bad}}, ErrorCode::InvalidOption, "size", "16 to 2048");
  expect_error({{"size", "1.5"}}, ErrorCode::MalformedOption, "size", "not an integer");
  EXPECT_EQ(parse({{"size", "16"}})->size, 16);
  EXPECT_EQ(parse({{"size", "2048"}})->size, 2048);
}

TEST(Options, BackgroundAcceptsKeywordsAndHexColours) {
  auto o = parse({{"background", "#ff8000"}});
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->background.kind, Background::Kind::Color);
  EXPECT_FLOAT_EQ(o->background.srgb[0], 1.0f);
  EXPECT_NEAR(o->background.srgb[1], 128 / 255.0, 1e-6);
  expect_error({{"background", "#ggg000"}}, ErrorCode::InvalidOption, "background", "hex");
  expect_error({{"background", "pink"}}, ErrorCode::InvalidOption, "background", "checker");
}

TEST(Options, BackgroundPatternParsesAndPrints) {
  auto o = parse({{"background", "pattern"}});
  ASSERT_TRUE(o.ok()) << o.error().detail;
  EXPECT_EQ(o->background.kind, Background::Kind::Pattern);
  EXPECT_EQ(to_string(o->background), "pattern");
  for (const char* kw : {"checker", "environment", "transparent", "pattern"})
    EXPECT_EQ(to_string(parse({{"background", kw}})->background), kw);
  EXPECT_EQ(to_string(parse({{"background", "#ff8000"}})->background), "#ff8000");
  expect_error({{"background", "Pattern"}}, ErrorCode::InvalidOption, "background", "pattern");
}

TEST(Options, UnknownAndRepeatedParametersAreErrors) {
  expect_error({{"iors", "1.5"}}, ErrorCode::InvalidOption, "iors", "unknown parameter");
  expect_error({{"ior", "1.5"}, {"ior", "2"}}, ErrorCode::MalformedOption, "ior", "more than once");
}

TEST(Options, EnvironmentNamesCannotNameAPath) {
  expect_error({{"environment", "../etc/passwd"}}, ErrorCode::InvalidOption, "environment",
               "not an environment name");
  EXPECT_TRUE(parse({{"environment", "empty_warehouse_01_1k"}}).ok());
}

TEST(Options, EnvironmentRotationIsFiniteDegreesFromMinus360To360) {
  EXPECT_EQ(parse({})->environment_rotation, 0.0);
  EXPECT_EQ(parse({{"environment_rotation", "90"}})->environment_rotation, 90.0);
  EXPECT_EQ(parse({{"environment_rotation", "-37.25"}})->environment_rotation, -37.25);
  EXPECT_EQ(parse({{"environment_rotation", "360"}})->environment_rotation, 360.0);
  EXPECT_EQ(parse({{"environment_rotation", "-360"}})->environment_rotation, -360.0);
  EXPECT_FALSE(std::signbit(parse({{"environment_rotation", "-0"}})->environment_rotation));
  for (const char* v : {"nan", "NaN", "inf", "-inf", "Infinity", "-Infinity", "1e400"})
    expect_error({{"environment_rotation", v}}, ErrorCode::InvalidOption, "environment_rotation",
                 "finite");
  for (const char* v : {"360.5", "-361", "1e9"})
    expect_error({{"environment_rotation", v}}, ErrorCode::InvalidOption, "environment_rotation",
                 "out of range");
  expect_error({{"environment_rotation", "ninety"}}, ErrorCode::MalformedOption,
               "environment_rotation", "not a number");
  expect_error({{"environment_rotation", ""}}, ErrorCode::MalformedOption, "environment_rotation",
               "empty");
}

TEST(Options, EnumsListTheirChoices) {
  expect_error({{"tonemap", "reinhard"}}, ErrorCode::InvalidOption, "tonemap",
               "pbr-neutral, aces, none");
  expect_error({{"model", "pbr"}}, ErrorCode::InvalidOption, "model", "physical, gltf");
  expect_error({{"format", "jpg"}}, ErrorCode::InvalidOption, "format", "png, exr");
}

TEST(Options, JpegWithATransparentBackgroundNamesBothFields) {
  expect_error({{"format", "jpeg"}, {"background", "transparent"}}, ErrorCode::InvalidOption,
               "format", "background=transparent");
  expect_error({{"background", "transparent"}, {"format", "jpeg"}}, ErrorCode::InvalidOption,
               "format", "format=jpeg has no alpha channel");
  EXPECT_TRUE(parse({{"format", "jpeg"}, {"background", "#ffffff"}}).ok());
  EXPECT_TRUE(parse({{"format", "webp"}, {"background", "transparent"}}).ok());
}

TEST(Options, WebpQualityIsLosslessByDefaultOr1To100) {
  auto d = parse({{"format", "webp"}});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, Format::Webp);
  EXPECT_EQ(d->webp_quality, 0);
  auto q = parse({{"format", "webp"}, {"webp_quality", "75"}});
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->webp_quality, 75);
  expect_error({{"webp_quality", "0"}}, ErrorCode::InvalidOption, "webp_quality", "1 to 100");
  expect_error({{"webp_quality", "101"}}, ErrorCode::InvalidOption, "webp_quality", "1 to 100");
}

TEST(Options, JpegAndAvifQualityAre90ByDefaultOr1To100) {
  auto d = parse({{"format", "jpeg"}, {"background", "#ffffff"}});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->jpeg_quality, 90);
  EXPECT_EQ(d->avif_quality, 90);
  auto q = parse({{"jpeg_quality", "1"}, {"avif_quality", "100"}});
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->jpeg_quality, 1);
  EXPECT_EQ(q->avif_quality, 100);
  for (const char* knob : {"jpeg_quality", "avif_quality"}) {
    expect_error({{knob, "0"}}, ErrorCode::InvalidOption, knob, "1 to 100");
    expect_error({{knob, "101"}}, ErrorCode::InvalidOption, knob, "1 to 100");
  }
}

TEST(Options, EveryFormatWordParses) {
  for (const auto word : option_words::kFormat) {
    auto o = parse({{"format", std::string(word)}});
    ASSERT_TRUE(o.ok()) << word;
    EXPECT_EQ(to_string(o->format), word);
  }
}

}  // namespace swatchd::api
