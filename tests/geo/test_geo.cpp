// Geodesy against published and independent values: GeographicLib's documented examples
// (example-UTMUPS.cpp, example-LocalCartesian.cpp) and PROJ 9 (pyproj 3.7, an independent
// implementation: EPSG:4979 -> EPSG:4978 for ENU, EPSG:326xx / 327xx for UTM).
#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/geo/geodesy.hpp"

namespace suma::geo {
namespace {

TEST(LocalFrame, CalaisFromParisAsGeographicLibDocuments) {
  const LocalFrame paris({48.0 + 50.0 / 60.0, 2.0 + 20.0 / 60.0, 0.0});
  const Eigen::Vector3d enu = paris.toEnu({50.9, 1.8, 0.0});
  EXPECT_NEAR(enu.x(), -37518.6390, 1e-3);  // PROJ: -37518.6390 229949.6535 -4260.4286
  EXPECT_NEAR(enu.y(), 229949.6535, 1e-3);
  EXPECT_NEAR(enu.z(), -4260.4286, 1e-3);
  const Geodetic g = paris.toWgs84({-38e3, 230e3, -4e3});
  EXPECT_NEAR(g.latitude_deg, 50.90033642, 1e-8);  // PROJ: 50.90033642 1.79317568 264.915
  EXPECT_NEAR(g.longitude_deg, 1.79317568, 1e-8);
  EXPECT_NEAR(g.altitude_m, 264.915, 1e-3);
}

TEST(LocalFrame, ShortOffsetsMatchProj) {
  // A simulated city's frame (suma sim's default origin) and one in the southern hemisphere.
  const LocalFrame karlsruhe({49.0, 8.4, 110.0});
  Geodetic g = karlsruhe.toWgs84({500.0, -300.0, 2.0});
  EXPECT_NEAR(g.latitude_deg, 48.9973022390, 1e-9);
  EXPECT_NEAR(g.longitude_deg, 8.4068327454, 1e-9);
  EXPECT_NEAR(g.altitude_m, 112.02662, 1e-4);  // 2 m up plus the earth's curvature over 583 m
  const LocalFrame sydney({-33.8688, 151.2093, 58.0});
  g = sydney.toWgs84({-1200.0, 800.0, -5.0});
  EXPECT_NEAR(g.latitude_deg, -33.8615869697, 1e-9);
  EXPECT_NEAR(g.longitude_deg, 151.1963319518, 1e-9);
  EXPECT_NEAR(g.altitude_m, 53.16312, 1e-4);
}

TEST(LocalFrame, RoundTripsAndKeepsDistances) {
  const LocalFrame f({49.0, 8.4, 110.0});
  const Geodetic o = f.toWgs84(Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(o.latitude_deg, 49.0);
  EXPECT_DOUBLE_EQ(o.longitude_deg, 8.4);
  EXPECT_NEAR(o.altitude_m, 110.0, 1e-9);
  for (const Eigen::Vector3d& enu : {Eigen::Vector3d(1234.5, -678.9, 12.3), Eigen::Vector3d(-5e3, 7e3, -40.0),
                                     Eigen::Vector3d(0.001, 0.002, -0.003)}) {
    const Eigen::Vector3d back = f.toEnu(f.toWgs84(enu));
    EXPECT_LT((back - enu).norm(), 1e-6) << enu.transpose();
  }
  // Two positions 1 km apart stay 1 km apart in the frame, wherever they are put.
  const Eigen::Vector3d a(300.0, 400.0, 5.0), b = a + Eigen::Vector3d(600.0, 800.0, 0.0);
  const LocalFrame g({-20.0, -60.0, 0.0});
  EXPECT_NEAR((g.toEnu(f.toWgs84(a)) - g.toEnu(f.toWgs84(b))).norm(), 1000.0, 1e-6);
}

TEST(LocalFrame, RejectsAnOriginThatIsNoPosition) {
  EXPECT_THROW(LocalFrame({91.0, 0.0, 0.0}), ConfigError);
  EXPECT_THROW(LocalFrame({NAN, 0.0, 0.0}), ConfigError);
  EXPECT_THROW(LocalFrame({0.0, INFINITY, 0.0}), ConfigError);
  EXPECT_THROW(LocalFrame({0.0, 0.0, NAN}), ConfigError);
}

TEST(Utm, BaghdadAsGeographicLibDocuments) {
  // example-UTMUPS.cpp prints "38n 444140.54 3684706.36" (PROJ: 444140.545 3684706.356).
  const UtmCoordinate c = toUtm(33.3, 44.4);
  EXPECT_EQ(c.zone, 38);
  EXPECT_TRUE(c.north);
  EXPECT_NEAR(c.easting_m, 444140.545, 1e-3);
  EXPECT_NEAR(c.northing_m, 3684706.356, 1e-3);
  const LatLon p = fromUtm({38, true, 444e3, 3688e3});  // PROJ: 33.32969947 44.39828639
  EXPECT_NEAR(p.latitude_deg, 33.32969947, 1e-8);
  EXPECT_NEAR(p.longitude_deg, 44.39828639, 1e-8);
}

TEST(Utm, ZonesHemispheresAndAForcedZone) {
  EXPECT_EQ(utmZone(49.0, 8.4), 32);
  EXPECT_EQ(utmZone(60.0, 5.0), 32);   // the Norway exception (31 by longitude alone)
  EXPECT_EQ(utmZone(78.0, 10.0), 33);  // Svalbard
  EXPECT_EQ(utmZone(85.0, 0.0), 0);    // UPS
  EXPECT_EQ(utmZone(-33.8688, 151.2093), 56);
  UtmCoordinate c = toUtm(49.0, 8.4);  // PROJ EPSG:32632: 456114.5959 5427629.2039
  EXPECT_EQ(c.zone, 32);
  EXPECT_NEAR(c.easting_m, 456114.5959, 1e-3);
  EXPECT_NEAR(c.northing_m, 5427629.2039, 1e-3);
  c = toUtm(-49.0, 8.4);  // EPSG:32732: 456114.5959 4572370.7961 (false northing 10000 km)
  EXPECT_FALSE(c.north);
  EXPECT_NEAR(c.easting_m, 456114.5959, 1e-3);
  EXPECT_NEAR(c.northing_m, 4572370.7961, 1e-3);
  c = toUtm(49.0, 8.4, 31);  // a map whose origin lies in zone 31; EPSG:32631: 894888.1534 5441519.3805
  EXPECT_EQ(c.zone, 31);
  EXPECT_NEAR(c.easting_m, 894888.1534, 1e-3);
  EXPECT_NEAR(c.northing_m, 5441519.3805, 1e-3);
  const LatLon back = fromUtm(c);
  EXPECT_NEAR(back.latitude_deg, 49.0, 1e-10);
  EXPECT_NEAR(back.longitude_deg, 8.4, 1e-10);
}

TEST(Utm, RejectsWhatIsNoPosition) {
  EXPECT_THROW(toUtm(95.0, 0.0), ConfigError);
  EXPECT_THROW(toUtm(NAN, 0.0), ConfigError);
  EXPECT_THROW(toUtm(49.0, 8.4, 61), ConfigError);
  EXPECT_THROW(toUtm(49.0, 8.4, 0), ConfigError);  // UPS is for the polar caps only
  EXPECT_THROW(fromUtm({70, true, 5e5, 5e6}), ConfigError);
  EXPECT_THROW(utmZone(-91.0, 0.0), ConfigError);
}

}  // namespace
}  // namespace suma::geo
