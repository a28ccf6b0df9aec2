#include <cmath>

#include <gtest/gtest.h>

#include "suma/core/units.hpp"

namespace suma {
namespace {

TEST(Units, DegreesAreTheSameDoublesAsBefore) {
  // The values every former local kDeg gave (M_PI / 180 and 3.14159265358979323846 / 180).
  EXPECT_EQ(kDegToRad, M_PI / 180.0);
  EXPECT_EQ(kDegToRad, 3.14159265358979323846 / 180.0);
  for (double deg : {-25.0, 0.205, 3.0, 26.9, 90.0, 179.99}) {
    EXPECT_EQ(deg2rad(deg), deg * (M_PI / 180.0)) << deg;
    EXPECT_EQ(rad2deg(deg * 0.01), deg * 0.01 / (M_PI / 180.0)) << deg;  // loop_closer's angleDeg form
  }
  EXPECT_EQ(rad2deg(kPi / 2), 90.0);
  EXPECT_NEAR(deg2rad(57.29577951308232), 1.0, 1e-15);
}

}  // namespace
}  // namespace suma
