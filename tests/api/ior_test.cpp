// KHR_materials_ior: f0 = ((ior-1)/(ior+1))^2, default 1.5, valid values 0 or >= 1.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

#include "api/material.hpp"

namespace swatchd::api {

TEST(Ior, F0MatchesTheSpecTableOfMaterials) {
  struct Row {
    const char* name;
    double ior;
  };
  for (const Row& r : {Row{"air", 1.0}, Row{"water", 1.33}, Row{"eyes", 1.38},
                       Row{"window glass", 1.52}, Row{"sapphire", 1.76}, Row{"diamond", 2.42}}) {
    const double expected = ((r.ior - 1) / (r.ior + 1)) * ((r.ior - 1) / (r.ior + 1));
    EXPECT_DOUBLE_EQ(dielectric_f0(r.ior), expected) << r.name;
  }
  EXPECT_EQ(dielectric_f0(1.0), 0.0);
  EXPECT_NEAR(dielectric_f0(1.33), 0.02006, 1e-5);
  EXPECT_NEAR(dielectric_f0(2.42), 0.172395, 1e-6);
}

TEST(Ior, DefaultIs1Point5WithF0OfExactly0Point04) {
  Material m;
  EXPECT_EQ(m.ior, 1.5);
  EXPECT_NEAR(dielectric_f0(kDefaultIor), 0.04, 1e-15);
}

TEST(Ior, ZeroIsTheInfiniteModeWithFresnelExactlyOne) {
  EXPECT_EQ(dielectric_f0(0.0), 1.0);
  EXPECT_TRUE(is_valid_ior(0.0));
}

TEST(Ior, F0IsStableNearOneAndAtTheLargestFloats) {
  // (ior-1) is exact near 1, so f0 is the square of a small exact number, never 0 or negative.
  EXPECT_NEAR(dielectric_f0(1 + 1e-7), 0.25e-14, 1e-20);
  EXPECT_GT(dielectric_f0(1 + 1e-7), 0.0);
  EXPECT_NEAR(dielectric_f0(1e8), 1.0 - 4e-8, 1e-12);
  EXPECT_TRUE(std::isfinite(dielectric_f0(FLT_MAX)));
  EXPECT_LE(dielectric_f0(FLT_MAX), 1.0);
  EXPECT_NEAR(dielectric_f0(1e30), 1.0, 1e-15);
}

TEST(Ior, ValuesBetweenZeroAndOneAndNonFiniteAreInvalid) {
  for (double bad : {0.5, -1.0, 0.999999, -1e-30, double(NAN), double(INFINITY)})
    EXPECT_FALSE(is_valid_ior(bad)) << bad;
  for (double good : {1.0, 1.0000001, 1.5, 1e30}) EXPECT_TRUE(is_valid_ior(good)) << good;
}

}  // namespace swatchd::api
