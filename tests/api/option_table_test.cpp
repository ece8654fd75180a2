// api/option_table.hpp against the parser: every word, bound and default the table declares is
// what api::parse_options accepts and produces, and every limit row reaches its Limits field.
#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <string>

#include "api/option_table.hpp"
#include "api/options.hpp"
#include "api/quality.hpp"

namespace swatchd::api {
namespace {

Expected<SwatchOptions> parse_one(std::string_view name, const std::string& value) {
  return parse_options({{std::string(name), value}}, Limits{});
}

TEST(OptionTable, NamesAreUniqueAndAreWhatTheParserKnows) {
  std::set<std::string_view> names;
  for (const OptionSpec& o : kOptionTable) EXPECT_TRUE(names.insert(o.name).second) << o.name;
  EXPECT_EQ(option_names().size(), names.size());
  auto unknown = parse_options({{"colour", "red"}}, Limits{});
  ASSERT_FALSE(unknown);
  for (const OptionSpec& o : kOptionTable)
    EXPECT_NE(unknown.error().detail.find(std::string(o.name)), std::string::npos) << o.name;
}

TEST(OptionTable, EveryWordParsesAndAnyOtherIsRefusedNamingTheWords) {
  for (const OptionSpec& o : kOptionTable) {
    if (o.kind != OptionKind::Choice) continue;
    for (const std::string_view w : o.choices) {
      auto r = parse_one(o.name, std::string(w));
      EXPECT_TRUE(r) << o.name << "=" << w << ": " << (r ? "" : r.error().detail);
    }
    auto bad = parse_one(o.name, "no-such-word");
    ASSERT_FALSE(bad) << o.name;
    EXPECT_EQ(bad.error().field, o.name);
    EXPECT_NE(bad.error().detail.find(std::string(o.choices.back())), std::string::npos)
        << bad.error().detail;
  }
}

TEST(OptionTable, EveryRangeIsInclusiveAndItsErrorNamesTheRule) {
  for (const OptionSpec& o : kOptionTable) {
    if (o.kind != OptionKind::Integer) continue;
    EXPECT_TRUE(parse_one(o.name, std::to_string(o.range.min))) << o.name;
    EXPECT_TRUE(parse_one(o.name, std::to_string(o.range.max))) << o.name;
    for (const long long v : {o.range.min - 1, o.range.max + 1}) {
      auto r = parse_one(o.name, std::to_string(v));
      ASSERT_FALSE(r) << o.name << "=" << v;
      if (v > std::numeric_limits<int>::max()) {  // not an int at all (seed's max is INT_MAX)
        EXPECT_EQ(r.error().code, ErrorCode::MalformedOption) << r.error().detail;
        continue;
      }
      EXPECT_EQ(r.error().code, ErrorCode::InvalidOption) << r.error().detail;
      EXPECT_NE(r.error().detail.find(std::string(o.help)), std::string::npos) << r.error().detail;
    }
  }
}

TEST(OptionTable, DefaultsAreWhatAnEmptyQueryGives) {
  auto r = parse_options({}, Limits{});
  ASSERT_TRUE(r);
  const SwatchOptions& o = *r;
  EXPECT_EQ(std::to_string(o.size), option("size").default_value);
  EXPECT_EQ(o.environment, option("environment").default_value);
  EXPECT_EQ(to_string(o.background), option("background").default_value);
  EXPECT_EQ(to_string(o.tonemap), option("tonemap").default_value);
  EXPECT_EQ(to_string(o.format), option("format").default_value);
  EXPECT_EQ(to_string(o.layout), option("layout").default_value);
  EXPECT_EQ(to_string(o.model), option("model").default_value);
  EXPECT_EQ(o.strict ? "true" : "false", option("strict").default_value);
  EXPECT_EQ(o.quality.preset, option("quality").default_value);
  EXPECT_EQ(std::to_string(o.quality.seed), option("seed").default_value);
  ASSERT_EQ(o.iors.size(), 1u);
  EXPECT_TRUE(o.iors[0].from_material);
  EXPECT_EQ(option("ior").default_value, "material");
  EXPECT_TRUE(o.materials.empty());
  EXPECT_EQ(option("material").default_value, "");
}

TEST(OptionTable, EnumWordsPrintBackAsTheyParse) {
  for (const char* name : {"tonemap", "format", "layout", "model", "background"}) {
    for (const std::string_view w : option(name).choices) {
      auto r = parse_one(name, std::string(w));
      ASSERT_TRUE(r) << name << "=" << w;
      const std::string printed = std::string(name) == "tonemap"  ? to_string(r->tonemap)
                                  : std::string(name) == "format" ? to_string(r->format)
                                  : std::string(name) == "layout" ? to_string(r->layout)
                                  : std::string(name) == "model"  ? to_string(r->model)
                                                                  : to_string(r->background);
      EXPECT_EQ(printed, w);
    }
  }
}

TEST(OptionTable, QualityWordsAreThePresetsInOrder) {
  const auto& presets = quality_presets();
  const auto& words = option("quality").choices;
  ASSERT_EQ(presets.size(), words.size());
  for (std::size_t i = 0; i < words.size(); ++i) EXPECT_EQ(presets[i].preset, words[i]);
  for (const Quality& q : presets) {  // /v1/info writes each preset's knobs with the words
    for (const char* knob : {"integrator", "lighting", "precision"}) {
      const std::string word = quality_json(q)[knob].get<std::string>();
      EXPECT_GE(choice_index(option(knob), word), 0) << q.preset << " " << knob << " " << word;
    }
  }
}

TEST(OptionTable, KnobsOverrideThePresetAndMarkItCustom) {
  for (const OptionSpec& o : kOptionTable) {
    if (!o.knob) continue;
    const std::string value = o.kind == OptionKind::Integer ? std::to_string(o.range.min)
                                                            : std::string(o.choices.front());
    auto r = parse_options({{"quality", "draft"}, {std::string(o.name), value}}, Limits{});
    ASSERT_TRUE(r) << o.name;
    EXPECT_EQ(r->quality.preset, "draft+custom") << o.name;
  }
  auto plain = parse_options({{"quality", "draft"}}, Limits{});
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->quality.preset, "draft");
}

TEST(LimitTable, EveryRowSetsAndReadsItsOwnFieldNamedByFlagAndVariable) {
  std::set<std::string_view> flags, envs, keys;
  for (const LimitSpec& l : kLimitTable) {
    EXPECT_TRUE(flags.insert(l.flag).second) << l.flag;
    EXPECT_TRUE(envs.insert(l.env).second) << l.env;
    EXPECT_TRUE(keys.insert(l.key).second) << l.key;
    std::string env = "SWATCHD_";
    for (char c : l.flag) env += c == '-' ? '_' : static_cast<char>(std::toupper(c));
    EXPECT_EQ(l.env, env);
    Limits limits;
    l.set(limits, 12345);
    EXPECT_EQ(l.get(limits), 12345u) << l.key;
    for (const LimitSpec& other : kLimitTable) {  // no other field moved
      if (other.key != l.key) {
        EXPECT_EQ(other.get(limits), other.get(Limits{})) << other.key;
      }
    }
  }
}

}  // namespace
}  // namespace swatchd::api
