// The map-to-ENU estimate against synthetic exact truth: a known transform recovered, outliers
// rejected and counted, the refusals (too few, collinear, all invalid, all outliers), fixes in another
// UTM zone, and the LAS writer's bytes.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "suma/core/units.hpp"
#include "suma/geo/georef.hpp"
#include "suma/geo/georef_io.hpp"
#include "suma/geo/gnss_factors.hpp"

namespace suma::geo {
namespace {

Eigen::Isometry3d truthTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(deg2rad(37.0), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(deg2rad(1.5), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(deg2rad(-0.8), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(12.0, -7.5, 1.2);
  return T;
}

/// A drive at 10 Hz: straight east for `straight` scans, then (if turn) a quarter circle and north.
Trajectory drive(std::size_t scans, bool turn, double speed = 8.0) {
  Trajectory t;
  Eigen::Vector2d p(0, 0);
  double heading = 0.0;
  for (std::size_t i = 0; i < scans; ++i) {
    if (turn && i > scans / 3 && heading < kPi / 2) heading = std::min(kPi / 2, heading + 0.05);
    p += 0.1 * speed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    StampedPose s;
    s.timestamp_s = 1000.0 + 0.1 * static_cast<double>(i);
    s.T_world_sensor.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.T_world_sensor.translation() = Eigen::Vector3d(p.x(), p.y(), 0.02 * static_cast<double>(i % 7));
    t.push_back(s);
  }
  return t;
}

const Geodetic kOrigin{49.0, 8.4, 110.0};

Eigen::Isometry3d leverArm() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.81, 0.32, -0.80);  // KITTI's IMU in the velodyne frame
  return T;
}

/// Fixes at times between the scans, from the truth transform (exact unless noise is given).
std::vector<GnssFix> fixesFor(const Trajectory& t, const Eigen::Isometry3d& T_enu_map, bool attitude,
                              const Geodetic& origin = kOrigin, double noise = 0.0, std::uint64_t seed = 3) {
  const LocalFrame frame(origin);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::vector<GnssFix> out;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double time = t[i].timestamp_s + 0.037;
    const Eigen::Isometry3d T = *interpolatePose(t, time, 1.0) * leverArm();
    const Eigen::Vector3d enu =
        T_enu_map * T.translation() + noise * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    const Geodetic g = frame.toWgs84(enu);
    GnssFix f;
    f.timestamp_s = time;
    f.latitude_deg = g.latitude_deg;
    f.longitude_deg = g.longitude_deg;
    f.altitude_m = g.altitude_m;
    f.quality = gnss_quality::kRtkFloat;
    if (attitude) {
      const Eigen::Matrix3d R = T_enu_map.linear() * T.linear();  // R = Rz(yaw) Ry(pitch) Rx(roll)
      f.pitch_rad = std::asin(-R(2, 0));
      f.roll_rad = std::atan2(R(2, 1), R(2, 2));
    }
    out.push_back(f);
  }
  return out;
}

GeorefOptions options() {
  GeorefOptions o;
  o.T_sensor_gnss = leverArm();
  o.origin = kOrigin;
  return o;
}

void expectTransform(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol_m, double tol_rad) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tol_m);
  EXPECT_LT(Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle(), tol_rad);
}

TEST(Georef, RecoversAKnownTransformFromATurningDrive) {
  const Trajectory t = drive(300, true);
  const Georeference g = estimateGeoreference(t, fixesFor(t, truthTransform(), false), options());
  EXPECT_EQ(g.gravity, Gravity::kFitted);
  expectTransform(g.T_enu_map, truthTransform(), 1e-6, 1e-8);
  EXPECT_EQ(g.fixes_used, 299u);
  EXPECT_EQ(g.fixes_outliers, 0u);
  EXPECT_LT(g.residual_rms_m, 1e-6);
  EXPECT_EQ(g.utm_zone, 32);
  EXPECT_EQ(g.epsg, 32632);
}

TEST(Georef, StraightDriveWithAttitudeLevelsTheMapAndFitsTheHeading) {
  const Trajectory t = drive(22, false);  // 17 m straight, like KITTI 0048
  const Georeference g = estimateGeoreference(t, fixesFor(t, truthTransform(), true), options());
  EXPECT_EQ(g.gravity, Gravity::kAttitude);
  expectTransform(g.T_enu_map, truthTransform(), 1e-6, 1e-8);
}

TEST(Georef, RejectsMultipathOutliersAndCountsThem) {
  const Trajectory t = drive(600, true);
  std::vector<GnssFix> fixes = fixesFor(t, truthTransform(), false, kOrigin, 0.3);
  const LocalFrame frame(kOrigin);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t injected = 0;
  for (GnssFix& f : fixes) {
    if (u(rng) >= 0.05) continue;
    const double r = 10.0 + 20.0 * u(rng), a = 2 * kPi * u(rng);  // a 10-30 m jump
    const Eigen::Vector3d e = frame.toEnu({f.latitude_deg, f.longitude_deg, f.altitude_m}) +
                              Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
    const Geodetic g = frame.toWgs84(e);
    f.latitude_deg = g.latitude_deg, f.longitude_deg = g.longitude_deg;
    ++injected;
  }
  ASSERT_GT(injected, 15u);
  const Georeference g = estimateGeoreference(t, fixes, options());
  EXPECT_EQ(g.fixes_outliers, injected);
  EXPECT_EQ(g.fixes_used, fixes.size() - injected);
  EXPECT_EQ(total(g.rejected), injected);
  expectTransform(g.T_enu_map, truthTransform(), 0.1, deg2rad(0.05));
  EXPECT_NEAR(g.residual_horizontal_rms_m, 0.3 * std::sqrt(2.0), 0.05);
  EXPECT_GT(g.horizontal_uncertainty_m, 0.0);
  EXPECT_LT(g.horizontal_uncertainty_m, 0.2);
}

TEST(Georef, RefusesTooFewFixes) {
  const Trajectory t = drive(300, true);
  std::vector<GnssFix> fixes = fixesFor(t, truthTransform(), false);
  fixes.resize(3);
  try {
    estimateGeoreference(t, fixes, options());
    FAIL() << "three fixes accepted";
  } catch (const GeorefError& e) {
    EXPECT_NE(std::string(e.what()).find("3 usable GNSS fixes within the trajectory, at least 4 needed"),
              std::string::npos)
        << e.what();
  }
}

TEST(Georef, RefusesCollinearFixesWithoutAttitude) {
  const Trajectory t = drive(200, false);
  try {
    estimateGeoreference(t, fixesFor(t, truthTransform(), false), options());
    FAIL() << "collinear fixes accepted";
  } catch (const GeorefError& e) {
    EXPECT_NE(std::string(e.what()).find("lie on a line"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rotation about the line is unobservable"), std::string::npos);
  }
}

TEST(Georef, RefusesWhenNoFixIsValidAndSaysWhy) {
  const Trajectory t = drive(100, true);
  std::vector<GnssFix> fixes = fixesFor(t, truthTransform(), false);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    if (i % 3 == 0) fixes[i].quality = gnss_quality::kInvalid;
    if (i % 3 == 1) fixes[i].latitude_deg = NAN;
    if (i % 3 == 2) fixes[i].latitude_deg = fixes[i].longitude_deg = 0.0;
  }
  try {
    estimateGeoreference(t, fixes, options());
    FAIL() << "invalid fixes accepted";
  } catch (const GeorefError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("none of the 99 GNSS fixes is usable"), std::string::npos) << m;
    EXPECT_NE(m.find("33 quality 0 (no fix)"), std::string::npos) << m;
    EXPECT_NE(m.find("33 empty position (NaN)"), std::string::npos) << m;
    EXPECT_NE(m.find("33 empty position (0, 0)"), std::string::npos) << m;
  }
}

TEST(Georef, RefusesWhenNoRigidTransformExplainsTheFixes) {
  const Trajectory t = drive(100, true);
  std::vector<GnssFix> fixes = fixesFor(t, truthTransform(), false);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);  // +-100 m scatter
  for (GnssFix& f : fixes) f.latitude_deg += u(rng), f.longitude_deg += u(rng);
  EXPECT_THROW(estimateGeoreference(t, fixes, options()), GeorefError);
}

TEST(Georef, FixesOutsideTheTrajectoryAreCountedNotUsed) {
  const Trajectory t = drive(300, true);
  std::vector<GnssFix> fixes = fixesFor(t, truthTransform(), false);
  GnssFix late = fixes.back();
  late.timestamp_s += 100.0;
  fixes.push_back(late);
  const Georeference g = estimateGeoreference(t, fixes, options());
  EXPECT_EQ(g.rejected.at("outside the trajectory's time span"), 1u);
  EXPECT_EQ(g.fixes_used, fixes.size() - 1);
}

TEST(Georef, FixesInTheNextUtmZoneStayInTheOriginsZone) {
  const Geodetic origin{49.0, 5.999, 200.0};  // zone 31; the drive goes east across 6 deg into zone 32
  const Trajectory t = drive(400, true, 10.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const auto fixes = fixesFor(t, T, false, origin);
  ASSERT_EQ(utmZone(fixes.front().latitude_deg, fixes.front().longitude_deg), 31);
  ASSERT_EQ(utmZone(fixes.back().latitude_deg, fixes.back().longitude_deg), 32);
  GeorefOptions o = options();
  o.origin.reset();  // the first fix
  const Georeference g = estimateGeoreference(t, fixes, o);
  EXPECT_EQ(g.utm_zone, 31);
  EXPECT_EQ(g.epsg, 32631);
  const Georeferencer geo(g);
  const Eigen::Vector3d p = t.back().T_world_sensor.translation();
  const Eigen::Vector3d u = geo.toUtm(p);
  EXPECT_GT(u.x(), 500000.0 + 200000.0);  // far east of zone 31's central meridian (3 deg)
  const LatLon back = fromUtm({31, true, u.x(), u.y()});
  const Geodetic w = geo.toWgs84(p);
  EXPECT_NEAR(back.latitude_deg, w.latitude_deg, 1e-9);
  EXPECT_NEAR(back.longitude_deg, w.longitude_deg, 1e-9);
  EXPECT_GT(w.longitude_deg, 6.0);
}

TEST(Georef, OriginIsRangeChecked) {
  EXPECT_THROW(checkedOrigin(91.0, 8.0, 0.0), ConfigError);
  EXPECT_THROW(checkedOrigin(49.0, 181.0, 0.0), ConfigError);
  EXPECT_THROW(checkedOrigin(49.0, 8.0, NAN), ConfigError);
  EXPECT_THROW(checkedOrigin(49.0, 8.0, 20000.0), ConfigError);
  EXPECT_NO_THROW(checkedOrigin(-90.0, -180.0, -50.0));
  GeorefOptions o = options();
  o.origin = Geodetic{95.0, 8.0, 0.0};
  const Trajectory t = drive(100, true);
  EXPECT_THROW(estimateGeoreference(t, fixesFor(t, truthTransform(), false), o), ConfigError);
}

TEST(Georef, InterpolatesBetweenScansAndNotAcrossGaps) {
  Trajectory t = drive(3, false);
  t[2].timestamp_s += 5.0;
  const auto mid = interpolatePose(t, t[0].timestamp_s + 0.05, 0.5);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(
      (mid->translation() - 0.5 * (t[0].T_world_sensor.translation() + t[1].T_world_sensor.translation()))
          .norm(),
      0.0, 1e-12);
  EXPECT_FALSE(interpolatePose(t, t[1].timestamp_s + 1.0, 0.5));  // a 5 s gap
  EXPECT_FALSE(interpolatePose(t, t[0].timestamp_s - 0.01, 0.5));
}

TEST(GnssFactors, BendADriftingTrajectoryOntoTheFixes) {
  // The truth drive, fixes from it (0.3 m noise, every 20th fix a 15 m multipath jump), and an
  // odometry that drifts 0.03 deg per metre in heading: the rigid fit cannot follow, the factors can.
  const Trajectory truth = drive(600, true);
  std::vector<GnssFix> fixes = fixesFor(truth, truthTransform(), false, kOrigin, 0.3);
  const LocalFrame frame(kOrigin);
  for (std::size_t i = 0; i < fixes.size(); i += 20) {
    const Eigen::Vector3d e =
        frame.toEnu({fixes[i].latitude_deg, fixes[i].longitude_deg, fixes[i].altitude_m});
    const Geodetic g = frame.toWgs84(e + Eigen::Vector3d(15.0, 0.0, 0.0));
    fixes[i].latitude_deg = g.latitude_deg, fixes[i].longitude_deg = g.longitude_deg;
  }
  Trajectory drifted = truth;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    Eigen::Isometry3d d = truth[i - 1].T_world_sensor.inverse() * truth[i].T_world_sensor;
    d.linear() =
        d.linear() * Eigen::AngleAxisd(deg2rad(0.03) * d.translation().norm(), Eigen::Vector3d::UnitZ())
                         .toRotationMatrix();
    drifted[i].T_world_sensor = drifted[i - 1].T_world_sensor * d;
  }
  auto maxError = [&](const Trajectory& t, const Georeference& g) {
    double e = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Eigen::Vector3d p = g.T_enu_map * t[i].T_world_sensor.translation();
      e = std::max(e, (p - truthTransform() * truth[i].T_world_sensor.translation()).head<2>().norm());
    }
    return e;
  };
  const GeorefOptions o = options();
  const Georeference rigid = estimateGeoreference(drifted, fixes, o);
  ASSERT_TRUE(gnssFactorsNeeded(rigid));  // most fixes disagree with the rigid transform
  EXPECT_FALSE(gnssFactorsNeeded(estimateGeoreference(truth, fixes, o)));
  const GnssFactorResult bent = georeferenceWithGnssFactors(drifted, fixes, o);
  const double before = maxError(drifted, rigid), after = maxError(bent.poses, bent.georeference);
  EXPECT_GT(before, 5.0);
  EXPECT_LT(after, 1.0) << "rigid " << before;
  EXPECT_EQ(bent.georeference.fixes_outliers, (fixes.size() + 19) / 20);  // the multipath ones
  EXPECT_EQ(bent.corrections.size(), drifted.size());
}

TEST(OnlineGnssFactors, ALateFixGoesInItsPlace) {
  // Over the deployment a lossless resend reaches the graph after later fixes (decision 104).
  OnlineGnssFactors online;
  for (const double t : {1.0, 2.0, 4.0, 3.0, 0.5, 4.0}) {
    GnssFix f;
    f.timestamp_s = t;
    online.addFix(f);
  }
  std::vector<double> times;
  for (const GnssFix& f : online.fixesSoFar()) times.push_back(f.timestamp_s);
  EXPECT_EQ(times, (std::vector<double>{0.5, 1.0, 2.0, 3.0, 4.0, 4.0}));
}

TEST(UtmWkt, NamesTheZoneAndRefusesUps) {
  EXPECT_NE(utmWkt(32, true).find("AUTHORITY[\"EPSG\",\"32632\"]]"), std::string::npos);
  EXPECT_NE(utmWkt(56, false).find("PARAMETER[\"central_meridian\",153]"), std::string::npos);
  EXPECT_NE(utmWkt(56, false).find("PARAMETER[\"false_northing\",10000000]"), std::string::npos);
  EXPECT_THROW(utmWkt(0, true), ConfigError);
}

/// A PLY in suma's surfel layout (pipeline::writeSurfelPly's header).
void writePly(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      << "property float nz\nproperty float radius\nproperty float stability\nproperty uint created_scan\n"
      << "property uint updated_scan\nend_header\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const float v[8] = {points[i].x(), points[i].y(), points[i].z(), 0, 0, 1, 0.25f, 3.0f};
    const std::uint32_t s[2] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
    out.write(reinterpret_cast<const char*>(s), sizeof(s));
  }
}

template <class T>
T at(const std::vector<char>& b, std::size_t offset) {
  T v;
  std::memcpy(&v, &b[offset], sizeof(T));
  return v;
}

TEST(LasWriter, WritesLas14Format7InUtmWithTheWktAndMillimetres) {
  const Trajectory t = drive(300, true);
  const Georeference g = estimateGeoreference(t, fixesFor(t, truthTransform(), false), options());
  const Georeferencer geo(g);
  const std::string dir = testing::TempDir();
  const std::vector<Eigen::Vector3f> pts = {{0, 0, 0}, {100.25f, -3.5f, 2.0f}, {-40, 60, -1.5f}};
  writePly(dir + "/t.ply", pts);
  ASSERT_EQ(writeLasFromPly(dir + "/t.ply", dir + "/t.las", geo, t), 3u);
  std::ifstream in(dir + "/t.las", std::ios::binary);
  const std::vector<char> b((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(b.size(), 375u);
  EXPECT_EQ(std::string(b.data(), 4), "LASF");
  EXPECT_EQ(at<std::uint16_t>(b, 6) & 16, 16);  // WKT bit
  EXPECT_EQ(b[24], 1);
  EXPECT_EQ(b[25], 4);
  EXPECT_EQ(at<std::uint16_t>(b, 94), 375);
  const auto offset_to_points = at<std::uint32_t>(b, 96);
  EXPECT_EQ(at<std::uint32_t>(b, 100), 2u);  // VLRs
  EXPECT_EQ(static_cast<int>(static_cast<unsigned char>(b[104])), 7);
  const auto record = at<std::uint16_t>(b, 105);
  EXPECT_EQ(record, 36 + 20);
  EXPECT_EQ(at<std::uint64_t>(b, 247), 3u);
  // VLR 1: LASF_Projection / 2112 with the WKT.
  EXPECT_EQ(std::string(&b[375 + 2]), "LASF_Projection");
  EXPECT_EQ(at<std::uint16_t>(b, 375 + 18), 2112);
  EXPECT_EQ(std::string(&b[375 + 54]), utmWkt(32, true));
  EXPECT_EQ(b.size(), offset_to_points + 3u * record);
  const double scale = at<double>(b, 131);
  EXPECT_EQ(scale, 0.001);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::size_t r = offset_to_points + i * record;
    const Eigen::Vector3d expected = geo.toUtm(pts[i].cast<double>());
    for (int a = 0; a < 3; ++a) {
      const std::size_t k = static_cast<std::size_t>(a);
      const double v = at<std::int32_t>(b, r + 4 * k) * scale + at<double>(b, 155 + 8 * k);
      EXPECT_NEAR(v, expected[a], 0.0005 + 1e-9);
    }
    EXPECT_EQ(at<double>(b, r + 22), t[i].timestamp_s);
    EXPECT_EQ(at<float>(b, r + 36), 0.25f);
  }
}

TEST(LasWriter, RefusesAPlyOfAnotherLayout) {
  const Trajectory t = drive(300, true);
  const Georeferencer geo(estimateGeoreference(t, fixesFor(t, truthTransform(), false), options()));
  const std::string dir = testing::TempDir();
  {
    std::ofstream out(dir + "/other.ply");
    out << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n";
  }
  EXPECT_THROW(writeLasFromPly(dir + "/other.ply", dir + "/o.las", geo, t), InputError);
}

}  // namespace
}  // namespace suma::geo
