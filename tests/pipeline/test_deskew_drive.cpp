// Raw sweeps (decision 113): a simulated street drive whose every sweep was measured while moving,
// tracked with and without deskewing; the poses at the scans' times against the truth.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/routes.hpp"

namespace suma::pipeline {

namespace {

using test::GpuTest;

struct RawDrive {
  Trajectory truth;         // the sweeps' start poses, first at identity
  std::vector<Scan> scans;  // each cast from the poses along its sweep (with per-point times)
};

/// 40 scans along the `block` route at 8 m/s: a straight, then into the second corner (yaw 0.08 rad
/// per scan from its 31st scan on).
RawDrive rawDrive() {
  sim::CityOptions city;
  city.seed = 3;
  const Trajectory route = sim::sampleRoute(sim::builtinWaypoints("block", city.pitch()), city.ground, {});
  const std::size_t first = 60, n = 40;
  const sim::Scene scene = sim::generateCity(city);
  sim::LidarModel m = sim::LidarModel::preset("kitti_hdl64");
  m.max_range_m = 80.0;
  RawDrive d;
  const Eigen::Isometry3d T0inv = route[first].T_world_sensor.inverse();
  for (std::size_t i = first; i < first + n; ++i) {
    sim::ScanOptions o;
    o.seed = 3;
    o.scan_index = i;
    o.sweep_end = route[i + 1].T_world_sensor;
    Scan s = sim::simulateScan(scene, m, route[i].T_world_sensor, o);
    s.timestamp_s = 0.1 * static_cast<double>(i - first);
    d.scans.push_back(std::move(s));
    d.truth.push_back({0.1 * static_cast<double>(i - first), T0inv * route[i].T_world_sensor});
  }
  return d;
}

struct Tracked {
  Trajectory at_scans;  // the poses at the scans' times
  std::vector<ScanResult> results;
};

Tracked track(gpu::Context& ctx, const RawDrive& d, odometry::OdometryConfig::Deskew deskew,
              bool with_times) {
  PipelineConfig config;
  config.loops.enabled = false;
  config.odometry.deskew = deskew;
  SumaPipeline suma(ctx, config);
  Tracked t;
  for (Scan s : d.scans) {
    if (!with_times) s.time_offset_s.clear();
    t.results.push_back(suma.process(s));
  }
  t.at_scans = posesAtTimes(suma.finish(nullptr), suma.scanTimes());
  return t;
}

/// The mean error of the motion from scan to scan (translation, m), from the third scan on (the
/// first two have no motion to deskew with).
double stepError(const Trajectory& est, const Trajectory& truth) {
  double sum = 0.0;
  for (std::size_t i = 3; i < truth.size(); ++i) {
    const Eigen::Isometry3d de = est[i - 1].T_world_sensor.inverse() * est[i].T_world_sensor;
    const Eigen::Isometry3d dt = truth[i - 1].T_world_sensor.inverse() * truth[i].T_world_sensor;
    sum += (dt.inverse() * de).translation().norm();
  }
  return sum / static_cast<double>(truth.size() - 3);
}

}  // namespace

TEST_F(GpuTest, RawSweepsAreDeskewedByTimesAndByAzimuth) {
  using D = odometry::OdometryConfig::Deskew;
  const RawDrive d = rawDrive();
  ASSERT_EQ(d.scans.size(), 40u);
  ASSERT_EQ(d.scans[5].time_offset_s.size(), d.scans[5].points.size());

  const Tracked raw = track(ctx(), d, D::Off, true);
  const Tracked times = track(ctx(), d, D::Auto, true);   // auto: the scans have times
  const Tracked azimuth = track(ctx(), d, D::On, false);  // no times: by azimuth
  const Tracked none = track(ctx(), d, D::Auto, false);   // auto without times: as raw
  const double e_raw = stepError(raw.at_scans, d.truth), e_times = stepError(times.at_scans, d.truth);
  const double e_azimuth = stepError(azimuth.at_scans, d.truth), e_none = stepError(none.at_scans, d.truth);
  std::printf("mean scan-to-scan motion error over 40 raw sweeps: off %.4f m, times %.4f m, azimuth %.4f m\n",
              e_raw, e_times, e_azimuth);
  for (const auto* t : {&raw, &times, &azimuth}) {
    for (const auto& r : t->results) ASSERT_NE(r.status, TrackingStatus::Lost) << "scan " << r.index;
  }
  EXPECT_EQ(e_none, e_raw);
  // Measured: off 0.028 m, both deskews 0.008 m (a straight, then the start of a 10 m corner arc).
  EXPECT_LT(e_times, 0.4 * e_raw);
  EXPECT_LT(e_azimuth, 0.4 * e_raw);
  EXPECT_LT(e_times, 0.015);
  // A deskewed pose is at its sweep's middle: its time says so; the first scan has no motion yet.
  EXPECT_DOUBLE_EQ(times.results[0].timestamp_s, 0.0);
  EXPECT_NEAR(times.results[10].timestamp_s, 1.05, 1e-9);
  EXPECT_DOUBLE_EQ(raw.results[10].timestamp_s, 1.0);
  EXPECT_DOUBLE_EQ(times.at_scans[10].timestamp_s, 1.0);
  // What is stamped with the scan's time (the LCM pose) is the pose at the scan's time.
  for (const std::size_t i : {std::size_t{1}, std::size_t{10}, std::size_t{39}}) {
    EXPECT_TRUE(times.results[i].T_world_sensor_at_scan.isApprox(times.at_scans[i].T_world_sensor, 1e-9))
        << i;
    EXPECT_FALSE(times.results[i].T_world_sensor_at_scan.isApprox(times.results[i].T_world_sensor, 1e-6))
        << i;
    EXPECT_TRUE(raw.results[i].T_world_sensor_at_scan.isApprox(raw.results[i].T_world_sensor, 1e-15)) << i;
  }
}

}  // namespace suma::pipeline
