// sensor_fit: the first scan of a run against the sensor geometry (issue 18's silent nonsense).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "suma/core/sensor_fit.hpp"
#include "suma/core/units.hpp"

namespace suma {

namespace {

/// Rings at the given elevations (deg), 2000 points each at 10 m.
std::vector<Point> rings(const std::vector<double>& elevations_deg) {
  std::vector<Point> pts;
  for (const double e : elevations_deg) {
    for (int k = 0; k < 2000; ++k) {
      const double yaw = 2.0 * kPi * k / 2000.0, el = deg2rad(e);
      pts.push_back({static_cast<float>(10 * std::cos(el) * std::cos(yaw)),
                     static_cast<float>(10 * std::cos(el) * std::sin(yaw)),
                     static_cast<float>(10 * std::sin(el)), 0.0f});
    }
  }
  return pts;
}

std::vector<double> spaced(double from, double to, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(from + (to - from) * i / (n - 1));
  return v;
}

}  // namespace

TEST(SensorFit, SixteenBeamsInSixtyFourRowsDoNotFit) {
  const SensorGeometry hdl = SensorGeometry::preset("kitti_hdl64");
  const SensorFit fit = measureSensorFit(rings(spaced(-15, 15, 16)), hdl);
  EXPECT_EQ(fit.in_range, 32000u);
  EXPECT_LT(fit.rows_hit * 2, fit.rows_spanned);
  const auto why = sensorMisfit(fit, hdl);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("image rows of sensor 'kitti_hdl64'"), std::string::npos) << *why;
  // The same rings fit the VLP-16 preset: every row hit.
  const SensorGeometry vlp = SensorGeometry::preset("vlp16");
  const SensorFit f16 = measureSensorFit(rings(spaced(-15, 15, 16)), vlp);
  EXPECT_EQ(f16.rows_hit, 16);
  EXPECT_EQ(f16.rows_spanned, 16);
  EXPECT_FALSE(sensorMisfit(f16, vlp).has_value());
}

TEST(SensorFit, SixtyFourBeamsFitTheirPreset) {
  // The span of KITTI's measured elevation table (+1.937 .. -25.002 deg, docs/simulator.md) as the
  // reader delivers it, raised by the 0.205 deg elevation correction: its lowest ring lies 0.002 deg
  // below the image (-24.795 deg), as the table's lay below the paper's -25 deg.
  const SensorGeometry hdl = SensorGeometry::preset("kitti_hdl64");
  const SensorFit fit = measureSensorFit(rings(spaced(-24.797, 2.142, 64)), hdl);
  EXPECT_EQ(fit.in_fov, fit.in_range - 2000);
  EXPECT_GE(fit.rows_hit, 60);
  EXPECT_FALSE(sensorMisfit(fit, hdl).has_value());
}

TEST(SensorFit, PointsOutsideTheVerticalFieldOfView) {
  SensorGeometry up = SensorGeometry::preset("vlp16");
  up.name = "looking_up";
  up.fov_up_deg = 45.0;
  up.fov_down_deg = 25.0;
  const SensorFit fit = measureSensorFit(rings(spaced(-15, 15, 16)), up);
  EXPECT_EQ(fit.in_fov, 0u);
  const auto why = sensorMisfit(fit, up);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("32000 of 32000 points in range lie outside the vertical field of view"),
            std::string::npos)
      << *why;
}

TEST(SensorFit, TooFewPointsToTell) {
  const SensorGeometry hdl = SensorGeometry::preset("kitti_hdl64");
  std::vector<Point> few = rings({-10.0});
  few.resize(500);
  EXPECT_FALSE(sensorMisfit(measureSensorFit(few, hdl), hdl).has_value());
  // Out of range points do not count.
  EXPECT_EQ(measureSensorFit({{0.1f, 0.0f, 0.0f, 0.0f}, {200.0f, 0.0f, 0.0f, 0.0f}}, hdl).in_range, 0u);
}

}  // namespace suma
