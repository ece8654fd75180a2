// server/query: the request target's query string as api::Params.
#include <string>

#include <gtest/gtest.h>

#include "server/query.hpp"

namespace {

using namespace swatchd;

TEST(QueryParams, KeepsOrderAndRepeatedNames) {
  auto p = server::parse_query("/v1/swatches?size=64&ior=1.5&material=red&ior=2");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"size", "64"}, {"ior", "1.5"}, {"material", "red"}, {"ior", "2"}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, DecodesPercentAndPlus) {
  auto p = server::parse_query("/x?material=Red%20Car+Paint&background=%23ff0000");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"material", "Red Car Paint"}, {"background", "#ff0000"}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, NameWithoutValueAndEmptyPairs) {
  auto p = server::parse_query("/x?strict&&size=");
  ASSERT_TRUE(p.ok());
  api::Params want = {{"strict", ""}, {"size", ""}};
  EXPECT_EQ(*p, want);
}

TEST(QueryParams, NoQueryIsEmpty) {
  auto p = server::parse_query("/v1/swatches");
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p->empty());
}

TEST(QueryParams, BrokenEscapeIsMalformedOptionNamingTheParameter) {
  for (const char* target : {"/x?ior=1%", "/x?ior=1%2", "/x?ior=%g0"}) {
    auto p = server::parse_query(target);
    ASSERT_FALSE(p.ok()) << target;
    EXPECT_EQ(p.error().code, api::ErrorCode::MalformedOption);
    EXPECT_EQ(p.error().field, "ior") << target;
  }
}

TEST(QueryParams, DecodedCrlfStaysInTheValue) {
  auto p = server::parse_query("/x?material=a%0D%0AX-Injected:%20yes");
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), 1u);
  EXPECT_EQ((*p)[0].second, "a\r\nX-Injected: yes");  // the service validates it, no header sees it
}

}  // namespace
