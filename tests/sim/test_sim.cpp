// The procedural-city simulator: determinism, ray caster vs brute force, sensor model, routes,
// the written KITTI sequence, and scan statistics against a real KITTI scan.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/dataset_writer.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/routes.hpp"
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
  for (std::size_t i = 0; !differs && i < a.boxes().size(); ++i) differs = a.boxes()[i].max != c.boxes()[i].max;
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
  wall.add(SceneBox{Eigen::Vector3d(10, -50, -50), Eigen::Vector3d(11, 50, 50), Material::Facade, 0.5f, 1.0f});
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
      const Eigen::AngleAxisd turn(t[i - 1].T_world_sensor.linear().transpose() * t[i].T_world_sensor.linear());
      ASSERT_LT(turn.angle(), 6.0 * 3.14159265358979323846 / 180.0) << name << " step " << i;
    }
    // Closed loops: the end comes back near the start.
    EXPECT_LT((t.back().T_world_sensor.translation() - t.front().T_world_sensor.translation()).norm(), 10.0) << name;
  }
  EXPECT_THROW(builtinWaypoints("nowhere", 74.0), ConfigError);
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
  KittiDatasetWriter w(out);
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
  for (std::size_t i = 1; i < fixes.size(); ++i) max_gap = std::max(max_gap, fixes[i].timestamp_s - fixes[i - 1].timestamp_s);
  EXPECT_NEAR(max_gap, 15.0, 0.5);
  EXPECT_NEAR(fixes.front().latitude_deg, 49.0, 1e-4);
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
  const Scan sim = simulateScan(generateCity(c), LidarModel::preset("kitti_hdl64"), startPose(c), ScanOptions{});
  const ScanStats s = stats(sim);
  std::printf("real KITTI 0048 scan 0: %.0f points, median range %.1f m, ground %.2f, beyond 30 m %.2f\n", real.points,
              real.median_range, real.ground_fraction, real.far_fraction);
  std::printf("simulated HDL-64E:      %.0f points, median range %.1f m, ground %.2f, beyond 30 m %.2f\n", s.points,
              s.median_range, s.ground_fraction, s.far_fraction);
  // Generous bounds (docs/simulator.md): the same sensor in a similar street, not the same street.
  EXPECT_GT(s.points / real.points, 0.7);
  EXPECT_LT(s.points / real.points, 1.3);
  EXPECT_GT(s.median_range / real.median_range, 0.5);
  EXPECT_LT(s.median_range / real.median_range, 2.0);
  EXPECT_NEAR(s.ground_fraction, real.ground_fraction, 0.25);
}

}  // namespace
