// The procedural-city simulator: determinism, ray caster vs brute force, sensor model, routes,
// the written KITTI sequence, and scan statistics against a real KITTI scan.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/geo/geodesy.hpp"
#include "suma/io/rawlog_writer.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/dataset_writer.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/rings.hpp"
#include "suma/sim/routes.hpp"
#include "suma/sim/vehicles.hpp"
#include "test_data.hpp"

namespace {

using namespace suma;
using namespace suma::sim;

CityOptions smallCity(std::uint64_t seed) {
  CityOptions o;
  o.seed = seed;
  o.area = Eigen::Vector4d(-80.0, -80.0, 160.0, 160.0);
  return o;
}

Eigen::Isometry3d startPose(const CityOptions& o) {
  return sampleRoute(builtinWaypoints("block", o.pitch()), o.ground, RouteOptions{}).at(5).T_world_sensor;
}

bool sameBytes(const Scan& a, const Scan& b) {
  return a.points.size() == b.points.size() &&
         std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Point)) == 0;
}

TEST(SimCity, DeterministicPerSeed) {
  const Scene a = generateCity(smallCity(7)), b = generateCity(smallCity(7)), c = generateCity(smallCity(8));
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (std::size_t i = 0; i < a.boxes().size(); ++i) {
    ASSERT_EQ(a.boxes()[i].min, b.boxes()[i].min);
    ASSERT_EQ(a.boxes()[i].max, b.boxes()[i].max);
  }
  bool differs = a.boxes().size() != c.boxes().size();
  for (std::size_t i = 0; !differs && i < a.boxes().size(); ++i)
    differs = a.boxes()[i].max != c.boxes()[i].max;
  EXPECT_TRUE(differs) << "seeds 7 and 8 gave the same city";

  const LidarModel m = LidarModel::preset("kitti_hdl64");
  const auto T = startPose(smallCity(7));
  ScanOptions one, two;
  one.seed = two.seed = 7;
  one.threads = 1;
  two.threads = 2;
  const Scan s1 = simulateScan(a, m, T, one), s2 = simulateScan(b, m, T, two);
  EXPECT_TRUE(sameBytes(s1, s2)) << "same seed, different bytes (thread count must not matter)";
  const Scan s3 = simulateScan(c, m, T, one);
  EXPECT_FALSE(sameBytes(s1, s3));
  EXPECT_GT(s1.points.size(), 80000u);
}

TEST(SimScene, GridMatchesBruteForce) {
  const Scene s = generateCity(smallCity(3));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(-60.0, 140.0), z(0.3, 8.0), u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d o(x(rng), x(rng), z(rng) + defaultGround(0, 0));
    Eigen::Vector3d d(u(rng), u(rng), 0.5 * u(rng));
    if (i % 10 == 0) d = Eigen::Vector3d(u(rng) > 0 ? 1 : -1, 0, 0);  // axis-parallel rays too
    d.normalize();
    const auto key = static_cast<std::uint64_t>(i);
    const auto g = s.cast(o, d, 120.0, key), b = s.castBruteForce(o, d, 120.0, key);
    ASSERT_EQ(g.has_value(), b.has_value()) << "ray " << i;
    if (!g) continue;
    ++hits;
    EXPECT_NEAR(g->t, b->t, 1e-9) << "ray " << i;
  }
  EXPECT_GT(hits, 2000);
}

TEST(SimLidar, ElevationsRangeAndNoise) {
  for (const auto& name : LidarModel::presetNames()) {
    const LidarModel m = LidarModel::preset(name);
    const Scene s = generateCity(smallCity(5));
    const Scan scan = simulateScan(s, m, startPose(smallCity(5)), ScanOptions{});
    ASSERT_FALSE(scan.points.empty()) << name;
    for (const auto& p : scan.points) {
      const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      ASSERT_LE(r, m.max_range_m + 1e-3) << name;
      const double el = std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / 3.14159265358979323846;
      double best = 1e9;
      for (double e : m.elevations_deg) best = std::min(best, std::abs(e - el));
      ASSERT_LT(best, 0.01) << name << ": elevation " << el << " is not in the table";
      ASSERT_GE(p.intensity, 0.0f);
      ASSERT_LE(p.intensity, 1.0f);
    }
  }
  // A flat wall 10 m ahead: range residuals have the 2 cm noise.
  Scene wall;
  wall.add(
      SceneBox{Eigen::Vector3d(10, -50, -50), Eigen::Vector3d(11, 50, 50), Material::Facade, 0.5f, 1.0f});
  wall.build();
  LidarModel m = LidarModel::preset("kitti_hdl64");
  const Scan scan = simulateScan(wall, m, Eigen::Isometry3d::Identity(), ScanOptions{});
  double sum = 0, sum2 = 0;
  for (const auto& p : scan.points) {
    const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    const double expected = r * 10.0 / p.x;  // the noise-free range along this ray
    sum += r - expected;
    sum2 += (r - expected) * (r - expected);
  }
  const double n = static_cast<double>(scan.points.size());
  ASSERT_GT(n, 10000);
  const double std = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(std, 0.02, 0.004);
  // Dropouts: about 1 % of the rays that hit the wall.
  m.dropout = 0.0;
  const Scan all = simulateScan(wall, m, Eigen::Isometry3d::Identity(), ScanOptions{});
  EXPECT_NEAR(1.0 - n / static_cast<double>(all.points.size()), 0.01, 0.003);
}

double elevationDeg(const Point& p) {
  return std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / 3.14159265358979323846;
}

// The kitti_hdl64 table against a real scan: KITTI's rings, split at the seam straight ahead, fit
// the table's elevations. Tolerance 0.05 deg (rings 0-62; 0.2 deg for ring 63, which has few
// points beyond 4 m); the former linear two-block table is off by up to 0.2 deg and fails it.
TEST(SimLidar, KittiElevationTableMatchesRealScan) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  io::SourceOptions as_recorded;  // the table is where KITTI places its points (decision 116)
  as_recorded.kitti_vertical_correction = false;
  const auto src = io::openSource(drive, as_recorded);
  const std::vector<double> table = LidarModel::preset("kitti_hdl64").elevations_deg;
  ASSERT_EQ(table.size(), 64u);
  for (std::size_t i : {std::size_t{0}, src->size() - 1}) {
    const Scan scan = src->read(i);
    const auto rings = splitRings(scan, 0.0);
    ASSERT_EQ(rings.size(), 64u) << "scan " << i;
    std::size_t in_rings = 0;
    for (std::size_t r = 0; r < 64; ++r) {
      in_rings += rings[r].size();
      const RingElevation f = fitRingElevation(scan, rings[r]);
      ASSERT_GT(f.points, 0u) << "scan " << i << " ring " << r;
      EXPECT_NEAR(f.elevation_deg, table[r], r == 63 ? 0.2 : 0.05) << "scan " << i << " ring " << r;
      EXPECT_NEAR(f.offset_m, r < 32 ? 0.2 : 0.12, 0.015) << "scan " << i << " ring " << r;
    }
    EXPECT_GT(static_cast<double>(in_rings), 0.99 * static_cast<double>(scan.points.size())) << "scan " << i;
  }
}

TEST(SimLidar, KittiHdl64SimulatedRingsAtTheTable) {
  const LidarModel m = LidarModel::preset("kitti_hdl64");
  for (std::size_t r = 1; r < m.elevations_deg.size(); ++r)
    ASSERT_LT(m.elevations_deg[r], m.elevations_deg[r - 1]) << r;
  const CityOptions c = smallCity(6);
  const Scan scan = simulateScan(generateCity(c), m, startPose(c), ScanOptions{});
  const auto rings = splitRings(scan, 180.0);  // the simulator's rings start behind
  ASSERT_EQ(rings.size(), 64u);
  for (std::size_t r = 0; r < 64; ++r) {
    ASSERT_GT(rings[r].size(), 500u) << r;
    for (std::size_t i = rings[r].begin; i < rings[r].end; ++i) {
      ASSERT_NEAR(elevationDeg(scan.points[i]), m.elevations_deg[r], 0.01) << "ring " << r << " point " << i;
    }
    const RingElevation f = fitRingElevation(scan, rings[r]);
    if (f.points > 0) {
      EXPECT_NEAR(f.elevation_deg, m.elevations_deg[r], 0.01) << r;
      EXPECT_NEAR(f.offset_m, 0.0, 0.01) << r;  // one origin for every beam
    }
  }
}

/// A closed 40 x 40 m room around the origin: every ray of a sensor near the centre hits a wall.
Scene room() {
  Scene s;
  s.add(SceneBox{Eigen::Vector3d(-21, -21, -3), Eigen::Vector3d(21, 21, -2), Material::Ground, 0.3f, 1.0f});
  s.add(SceneBox{Eigen::Vector3d(-21, -21, 10), Eigen::Vector3d(21, 21, 11), Material::Facade, 0.3f, 1.0f});
  s.add(SceneBox{Eigen::Vector3d(20, -21, -3), Eigen::Vector3d(21, 21, 11), Material::Facade, 0.3f, 1.0f});
  s.add(SceneBox{Eigen::Vector3d(-21, -21, -3), Eigen::Vector3d(-20, 21, 11), Material::Facade, 0.3f, 1.0f});
  s.add(SceneBox{Eigen::Vector3d(-21, 20, -3), Eigen::Vector3d(21, 21, 11), Material::Facade, 0.3f, 1.0f});
  s.add(SceneBox{Eigen::Vector3d(-21, -21, -3), Eigen::Vector3d(21, -20, 11), Material::Facade, 0.3f, 1.0f});
  s.build();
  return s;
}

TEST(SimLidar, MotionDistortionShiftsTheEndOfTheSweep) {
  const Scene s = room();
  LidarModel m = LidarModel::preset("kitti_hdl64");
  m.range_noise_m = 0.0;
  m.dropout = 0.0;
  const double speed = 10.0;  // m/s along x: 1 m over the 0.1 s sweep
  ScanOptions still, moving;
  moving.sweep_end = Eigen::Isometry3d(Eigen::Translation3d(speed * 0.1, 0.0, 0.0));
  const Scan u = simulateScan(s, m, Eigen::Isometry3d::Identity(), still);
  const Scan d = simulateScan(s, m, Eigen::Isometry3d::Identity(), moving);
  EXPECT_TRUE(u.time_offset_s.empty());
  ASSERT_EQ(u.points.size(), static_cast<std::size_t>(64 * m.columns));
  ASSERT_EQ(d.points.size(), u.points.size());
  ASSERT_EQ(d.time_offset_s.size(), d.points.size());
  int start = 0, end = 0;
  for (std::size_t i = 0; i < u.points.size(); ++i) {
    const float t = d.time_offset_s[i];
    ASSERT_GE(t, 0.0f);
    ASSERT_LT(t, 0.1f);
    const Eigen::Vector3f pu(u.points[i].x, u.points[i].y, u.points[i].z),
        pd(d.points[i].x, d.points[i].y, d.points[i].z);
    if (std::abs(pu.x() - 20.0f) > 1e-3f) continue;  // the front wall only: 20 m ahead
    // Cast from x = speed t, the same sensor-frame ray is shorter by speed t / (its x component).
    const double want = speed * t * pu.norm() / pu.x();
    const double moved = (pd - pu).norm();
    if (t < 0.002f) {
      ++start;
      ASSERT_LT(moved, 0.03) << "point " << i << " at t " << t;
    } else if (t > 0.098f) {
      ++end;
      ASSERT_GT(moved, 0.95) << "point " << i << " at t " << t;
      ASSERT_NEAR(moved, want, 0.005) << "point " << i << " at t " << t;
    }
  }
  EXPECT_GT(start, 200);
  EXPECT_GT(end, 200);
  // The sweep starts facing forward and turns clockwise: right (-y) a quarter of the way through.
  EXPECT_NEAR(columnSweepFraction(m, m.columns / 2), 0.0, 1e-3);
  const Eigen::Vector3d right = beamDirection(m, 0, 3 * m.columns / 4);
  EXPECT_LT(right.y(), -0.99);
  EXPECT_NEAR(columnSweepFraction(m, 3 * m.columns / 4), 0.25, 1e-3);
}

TEST(SimLidar, UnitErrorsCastOffTheTableAndPlaceOnIt) {
  const Scene s = room();
  LidarModel exact = LidarModel::preset("kitti_hdl64");
  exact.range_noise_m = 0.0;
  exact.dropout = 0.0;
  LidarModel unit = exact, same = exact, other = exact;
  drawUnitErrors(unit, {0.1, 0.05, 0.03}, 7);
  drawUnitErrors(same, {0.1, 0.05, 0.03}, 7);
  drawUnitErrors(other, {0.1, 0.05, 0.03}, 8);
  ASSERT_EQ(unit.elevation_error_deg.size(), 64u);
  EXPECT_EQ(unit.elevation_error_deg, same.elevation_error_deg);  // fixed per unit (seed)
  EXPECT_EQ(unit.range_offset_m, same.range_offset_m);
  EXPECT_NE(unit.elevation_error_deg, other.elevation_error_deg);
  double sum_el = 0.0, sum_r = 0.0;
  for (std::size_t b = 0; b < 64; ++b) {
    sum_el += unit.elevation_error_deg[b] * unit.elevation_error_deg[b];
    sum_r += unit.range_offset_m[b] * unit.range_offset_m[b];
  }
  EXPECT_NEAR(std::sqrt(sum_el / 64.0), 0.1, 0.04);  // 1-sigma sizes, 64 draws
  EXPECT_NEAR(std::sqrt(sum_r / 64.0), 0.03, 0.012);

  // Range offsets alone: the same rays, each range longer by its beam's offset.
  LidarModel ranged = exact;
  ranged.range_offset_m = unit.range_offset_m;
  const Scan e = simulateScan(s, exact, Eigen::Isometry3d::Identity(), {});
  const Scan r = simulateScan(s, ranged, Eigen::Isometry3d::Identity(), {});
  ASSERT_EQ(e.points.size(), static_cast<std::size_t>(64 * exact.columns));
  ASSERT_EQ(r.points.size(), e.points.size());
  // Angles alone: every point lies on its beam's table direction, at another range than the exact
  // sensor's where the true beam meets the room elsewhere (the floor and the walls are oblique).
  LidarModel angled = exact;
  angled.elevation_error_deg = unit.elevation_error_deg;
  angled.azimuth_error_deg = unit.azimuth_error_deg;
  const Scan a = simulateScan(s, angled, Eigen::Isometry3d::Identity(), {});
  ASSERT_EQ(a.points.size(), e.points.size());
  std::size_t moved = 0;
  for (std::size_t i = 0; i < e.points.size(); ++i) {
    const int beam = static_cast<int>(i) / exact.columns, col = static_cast<int>(i) % exact.columns;
    const Eigen::Vector3d pe(e.points[i].x, e.points[i].y, e.points[i].z),
        pr(r.points[i].x, r.points[i].y, r.points[i].z), pa(a.points[i].x, a.points[i].y, a.points[i].z);
    ASSERT_NEAR(pr.norm() - pe.norm(), unit.range_offset_m[static_cast<std::size_t>(beam)], 1e-4) << i;
    ASSERT_GT(pa.normalized().dot(beamDirection(exact, beam, col)), 1.0 - 1e-9) << i;
    if (std::abs(pa.norm() - pe.norm()) > 1e-3) ++moved;
  }
  EXPECT_GT(moved, e.points.size() / 2);
}

TEST(SimVehicles, DeterministicAndDriving) {
  const CityOptions c = smallCity(4);
  CityOptions other = c;
  other.seed = 5;
  const MovingVehicles a(c, 30), b(c, 30), x(other, 30);
  ASSERT_EQ(a.size(), 30u);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (double t : {0.0, 3.7, 100.0}) {
      ASSERT_EQ(a.boxAt(i, t).min, b.boxAt(i, t).min) << i;
      ASSERT_EQ(a.boxAt(i, t).max, b.boxAt(i, t).max) << i;
    }
    differs = differs || a.boxAt(i, 0.0).min != x.boxAt(i, 0.0).min;
    const SceneBox b0 = a.boxAt(i, 0.0), b1 = a.boxAt(i, 1.0);
    const Eigen::Vector3d e = b0.max - b0.min;
    EXPECT_GT(std::max(e.x(), e.y()), 4.1) << i;  // car-sized
    EXPECT_LT(std::max(e.x(), e.y()), 5.1) << i;
    EXPECT_NEAR(std::min(e.x(), e.y()), 1.8, 1e-9) << i;
    const Eigen::Vector2d moved = (0.5 * (b1.min + b1.max) - 0.5 * (b0.min + b0.max)).head<2>();
    if (moved.norm() < 20.0) {  // not wrapped round at the area's edge
      EXPECT_NEAR(moved.norm(), a.speed(i), 1e-6) << i;
      EXPECT_LT(std::min(std::abs(moved.x()), std::abs(moved.y())), 1e-9) << i;  // along a street
    }
    EXPECT_GE(a.speed(i), 3.0);
    EXPECT_LE(a.speed(i), 7.0);
  }
  EXPECT_TRUE(differs) << "seeds 4 and 5 gave the same vehicles";
}

TEST(SimVehicles, HitAtDifferentPlacesFromAStillSensor) {
  const CityOptions c = smallCity(4);
  const Scene scene = generateCity(c);
  const MovingVehicles vehicles(c, 60);
  const LidarModel m = LidarModel::preset("kitti_hdl64");
  const Eigen::Isometry3d T = startPose(c);
  ScanOptions o;
  o.vehicles = &vehicles;
  // Vehicle points: inside (up to the 2 cm noise) one of the vehicles' boxes at that time.
  auto hits = [&](const Scan& s, double t) {
    std::vector<std::vector<Eigen::Vector3d>> per(vehicles.size());
    const std::vector<SceneBox> boxes = vehicles.boxesAt(t);
    for (const auto& p : s.points) {
      const Eigen::Vector3d w = T * Eigen::Vector3d(p.x, p.y, p.z);
      for (std::size_t i = 0; i < vehicles.size(); ++i) {
        const SceneBox& b = boxes[i];
        if ((w.array() > b.min.array() - 0.1).all() && (w.array() < b.max.array() + 0.1).all())
          per[i].push_back(w);
      }
    }
    return per;
  };
  o.time_s = 0.0;
  const Scan s0 = simulateScan(scene, m, T, o);
  EXPECT_TRUE(sameBytes(s0, simulateScan(scene, m, T, o))) << "same seed and time, different scans";
  o.time_s = 1.0;  // same scan_index: same noise, only the vehicles moved
  const Scan s1 = simulateScan(scene, m, T, o);
  EXPECT_FALSE(sameBytes(s0, s1));
  const auto h0 = hits(s0, 0.0), h1 = hits(s1, 1.0);
  int seen_twice = 0, moved = 0;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    if (h0[i].size() < 30 || h1[i].size() < 30) continue;
    ++seen_twice;
    Eigen::Vector3d m0 = Eigen::Vector3d::Zero(), m1 = Eigen::Vector3d::Zero();
    for (const auto& p : h0[i]) m0 += p / static_cast<double>(h0[i].size());
    for (const auto& p : h1[i]) m1 += p / static_cast<double>(h1[i].size());
    if ((m1 - m0).head<2>().norm() > 1.5) ++moved;  // 3-7 m/s for 1 s
  }
  std::printf("vehicles seen in both scans: %d, moved: %d\n", seen_twice, moved);
  EXPECT_GE(seen_twice, 1) << "no vehicle seen in both scans";
  EXPECT_EQ(moved, seen_twice);
  // Without vehicles the same scan has none of those points.
  const Scan plain = simulateScan(scene, m, T, ScanOptions{});
  std::size_t in0 = 0, in_plain = 0;
  for (const auto& v : h0) in0 += v.size();
  for (const auto& v : hits(plain, 0.0)) in_plain += v.size();
  EXPECT_GT(in0, in_plain + 100);
}

TEST(SimRoutes, ConstantSpeedNoJumps) {
  for (const auto& name : builtinRouteNames()) {
    RouteOptions o;
    o.speed_mps = 8.0;
    o.scans = 0;
    const Trajectory t = sampleRoute(builtinWaypoints(name, 74.0), defaultGround, o);
    ASSERT_GT(t.size(), 100u) << name;
    for (std::size_t i = 1; i < t.size(); ++i) {
      const Eigen::Vector3d d = t[i].T_world_sensor.translation() - t[i - 1].T_world_sensor.translation();
      const double v = d.norm() / (t[i].timestamp_s - t[i - 1].timestamp_s);
      ASSERT_NEAR(v, 8.0, 0.4) << name << " step " << i;
      const Eigen::AngleAxisd turn(t[i - 1].T_world_sensor.linear().transpose() *
                                   t[i].T_world_sensor.linear());
      ASSERT_LT(turn.angle(), 6.0 * 3.14159265358979323846 / 180.0) << name << " step " << i;
    }
    // Closed loops: the end comes back near the start.
    EXPECT_LT((t.back().T_world_sensor.translation() - t.front().T_world_sensor.translation()).norm(), 10.0)
        << name;
  }
  EXPECT_THROW(builtinWaypoints("nowhere", 74.0), ConfigError);
}

// A pose file's two passes over one road at heights 4 m apart (KITTI 02 has 4.4 m) meet halfway;
// a road passed once keeps its heights bit for bit.
TEST(SimRoutes, RevisitHeightsBecomeOneSurface) {
  auto pose = [](double x, double y, double z) {
    StampedPose p;
    p.T_world_sensor.translation() = Eigen::Vector3d(x, y, z);
    return p;
  };
  auto hill = [](double x) { return 0.01 * x + 0.5 * std::sin(x / 20.0); };
  Trajectory once;
  for (int i = 0; i <= 300; ++i) once.push_back(pose(i, 0.0, hill(i)));
  Trajectory twice = once;
  for (int i = 300; i >= 0; --i) twice.push_back(pose(i, 0.3, hill(i) + 4.0));  // back, 0.3 m beside

  const Trajectory before = once;
  EXPECT_EQ(reconcileRevisitHeights(once), 0.0);
  for (std::size_t i = 0; i < once.size(); ++i)
    ASSERT_EQ(once[i].T_world_sensor.translation().z(), before[i].T_world_sensor.translation().z()) << i;

  const double moved = reconcileRevisitHeights(twice);
  EXPECT_GT(moved, 1.8);
  EXPECT_LT(moved, 2.2);
  for (int x = 50; x <= 200; x += 10) {  // more than 100 m apart along the route
    const double out = twice[static_cast<std::size_t>(x)].T_world_sensor.translation().z();
    const double back = twice[static_cast<std::size_t>(601 - x)].T_world_sensor.translation().z();
    EXPECT_NEAR(out, back, 0.05) << "x " << x;
    EXPECT_NEAR(out, hill(x) + 2.0, 0.1) << "x " << x;
  }
  EXPECT_THROW(reconcileRevisitHeights(twice, 0.0), ConfigError);
}

TEST(SimDataset, OpensWithGroundTruth) {
  const std::string out = (std::filesystem::temp_directory_path() / "suma_test_sim_dataset").string();
  std::filesystem::remove_all(out);
  const CityOptions c = smallCity(2);
  const Scene scene = generateCity(c);
  RouteOptions ro;
  ro.scans = 4;
  const Trajectory poses = sampleRoute(builtinWaypoints("block", c.pitch()), c.ground, ro);
  const LidarModel m = LidarModel::preset("vlp16");
  KittiDatasetWriter w(out, m);
  std::vector<Scan> scans;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ScanOptions so;
    so.scan_index = i;
    scans.push_back(simulateScan(scene, m, poses[i].T_world_sensor, so));
    w.writeScan(i, scans.back());
  }
  w.finish(poses, simulateGnss(poses, GnssOptions{}));
  const auto src = io::openSource(w.sequenceDir());
  ASSERT_EQ(src->size(), 4u);
  EXPECT_TRUE(sameBytes(src->read(2), scans[2]));
  const auto gt = src->groundTruth();
  ASSERT_EQ(gt.size(), 1u);
  ASSERT_EQ(gt[0].poses.size(), 4u);
  const Eigen::Isometry3d T0_inv = poses[0].T_world_sensor.inverse();
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Matrix4d want = (T0_inv * poses[i].T_world_sensor).matrix();
    EXPECT_LT((gt[0].poses[i].T_world_sensor.matrix() - want).cwiseAbs().maxCoeff(), 1e-6) << i;
    EXPECT_NEAR(src->timestamp(i), 0.1 * static_cast<double>(i), 1e-9);
  }
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / "gnss.csv"));
  // The sequence reads its gnss.csv back (two levels up), every digit.
  const auto written = simulateGnss(poses, GnssOptions{});
  const auto read = src->gnss();
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].latitude_deg, written[i].latitude_deg) << i;
    EXPECT_EQ(read[i].longitude_deg, written[i].longitude_deg) << i;
    EXPECT_EQ(read[i].altitude_m, written[i].altitude_m) << i;
    EXPECT_EQ(read[i].horizontal_accuracy_m, written[i].horizontal_accuracy_m) << i;
    EXPECT_EQ(read[i].quality, gnss_quality::kSimulation) << i;
  }

  // The same drive as an MRPT rawlog (suma sim --rawlog): the same scans, bit for bit, and the fixes.
  const auto fixes = simulateGnss(poses, GnssOptions{});
  const std::string rawlog = out + "/drive.rawlog";
  w.writeRawlog(rawlog, fixes);
  const auto rl = io::openSource(rawlog);
  ASSERT_EQ(rl->size(), scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_TRUE(sameBytes(rl->read(i), scans[i])) << "scan " << i;
    EXPECT_NEAR(rl->timestamp(i) - rl->timestamp(0), 0.1 * static_cast<double>(i), 1e-6) << i;
  }
  EXPECT_EQ(io::readRawlogGnss(rawlog).size(), fixes.size());
}

TEST(SimGnss, NoiseAndOutage) {
  Trajectory t;
  for (int i = 0; i < 3000; ++i) {
    StampedPose p;
    p.timestamp_s = 0.1 * i;
    p.T_world_sensor.translation() = Eigen::Vector3d(0.8 * i, 0, 0);
    t.push_back(p);
  }
  const auto fixes = simulateGnss(t, GnssOptions{});
  EXPECT_LT(fixes.size(), 3000u - 150u + 1u);  // the 15 s outage and the dropped fixes
  EXPECT_GT(fixes.size(), 2700u);
  double max_gap = 0;
  for (std::size_t i = 1; i < fixes.size(); ++i)
    max_gap = std::max(max_gap, fixes[i].timestamp_s - fixes[i - 1].timestamp_s);
  EXPECT_NEAR(max_gap, 15.0, 0.5);
  EXPECT_NEAR(fixes.front().latitude_deg, 49.0, 1e-4);
}

TEST(SimGnss, FixesAreThePosesInTheOriginsLocalFrame) {
  // Without noise, bias, drops or outage every fix is its pose's position, east-north-up around the
  // origin on WGS84: geo::LocalFrame maps it back to within a micrometre, also 2 km out.
  Trajectory t;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.timestamp_s = 0.1 * i;
    p.T_world_sensor.translation() = Eigen::Vector3d(40.0 * i, -25.0 * i, 0.1 * i);
    t.push_back(p);
  }
  GnssOptions o;
  o.white_sigma_m = o.bias_sigma_m = o.outage_s = o.drop = 0.0;
  o.origin_lat_deg = -33.9;
  o.origin_lon_deg = 151.2;
  const auto fixes = simulateGnss(t, o);
  ASSERT_EQ(fixes.size(), t.size());
  const geo::LocalFrame frame({o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m});
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const Eigen::Vector3d enu =
        frame.toEnu({fixes[i].latitude_deg, fixes[i].longitude_deg, fixes[i].altitude_m});
    EXPECT_LT((enu - t[i].T_world_sensor.translation()).norm(), 1e-6) << "fix " << i;
  }
}

TEST(SimGnss, MultipathOutliersJumpTenToThirtyMetresAndAreListed) {
  Trajectory t;
  for (int i = 0; i < 2000; ++i) {
    StampedPose p;
    p.timestamp_s = 0.1 * i;
    p.T_world_sensor.translation() = Eigen::Vector3d(0.8 * i, 0.1 * i, 0);
    t.push_back(p);
  }
  GnssOptions o;
  o.white_sigma_m = o.bias_sigma_m = o.outage_s = o.drop = 0.0;
  o.outlier_fraction = 0.05;
  std::vector<std::size_t> outliers;
  const auto fixes = simulateGnss(t, o, &outliers);
  ASSERT_EQ(fixes.size(), t.size());
  EXPECT_GT(outliers.size(), 70u);  // 5 % of 2000: 100 expected
  EXPECT_LT(outliers.size(), 130u);
  const geo::LocalFrame frame({o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m});
  std::size_t k = 0;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const double d = (frame.toEnu({fixes[i].latitude_deg, fixes[i].longitude_deg, fixes[i].altitude_m}) -
                      t[i].T_world_sensor.translation())
                         .norm();
    if (k < outliers.size() && outliers[k] == i) {
      EXPECT_GE(d, 10.0 - 1e-6) << i;
      EXPECT_LE(d, 30.0 + 1e-6) << i;
      ++k;
    } else {
      EXPECT_LT(d, 1e-6) << i;
    }
  }
}

struct ScanStats {
  double points, median_range, ground_fraction, far_fraction;
};

ScanStats stats(const Scan& s) {
  std::vector<double> r;
  double ground = 0, far = 0;
  for (const auto& p : s.points) {
    r.push_back(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z));
    ground += p.z < -1.3;  // within ~0.4 m of the road under a sensor at 1.73 m
    far += r.back() > 30.0;
  }
  std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
  const double n = static_cast<double>(s.points.size());
  return {n, r[r.size() / 2], ground / n, far / n};
}

TEST(SimStatistics, CloseToRealKitti) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = io::openSource(drive);
  const ScanStats real = stats(src->read(0));
  const CityOptions c = smallCity(1);
  const Scan sim =
      simulateScan(generateCity(c), LidarModel::preset("kitti_hdl64"), startPose(c), ScanOptions{});
  const ScanStats s = stats(sim);
  std::printf("real KITTI 0048 scan 0: %.0f points, median range %.1f m, ground %.2f, beyond 30 m %.2f\n",
              real.points, real.median_range, real.ground_fraction, real.far_fraction);
  std::printf("simulated HDL-64E:      %.0f points, median range %.1f m, ground %.2f, beyond 30 m %.2f\n",
              s.points, s.median_range, s.ground_fraction, s.far_fraction);
  // Generous bounds (docs/simulator.md): the same sensor in a similar street, not the same street.
  EXPECT_GT(s.points / real.points, 0.7);
  EXPECT_LT(s.points / real.points, 1.3);
  EXPECT_GT(s.median_range / real.median_range, 0.5);
  EXPECT_LT(s.median_range / real.median_range, 2.0);
  EXPECT_NEAR(s.ground_fraction, real.ground_fraction, 0.25);
}

}  // namespace
