// The per-scan loop on a synthetic drive with exact ground truth and on the real KITTI drives:
// accuracy, a stopped car, determinism. Thresholds and measured values: docs/benchmarks.md.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/eval/segment_metric.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/sim/analytic_scene.hpp"
#include "test_data.hpp"

namespace suma::pipeline {

namespace {

using test::GpuTest;

/// Runs a drive as `suma run` does: loop closure on with the background pose graph (unless
/// `loops` is false); the trajectory is the final one, after the last optimisation.
Trajectory runDrive(gpu::Context& ctx, const io::ScanSource& src, std::vector<ScanResult>* results = nullptr,
                    bool loops = true, std::vector<loop::LoopEvent>* events = nullptr) {
  PipelineConfig config;
  config.loops.enabled = loops;
  SumaPipeline suma(ctx, config);
  OptimiserLink graph;
  if (loops) suma.setPoseGraphLink(&graph);
  for (std::size_t i = 0; i < src.size(); ++i) {
    const ScanResult r = suma.process(src.read(i));
    if (results) results->push_back(r);
  }
  const Trajectory t = suma.finish(loops ? &graph : nullptr);
  if (events) *events = suma.loopEvents();
  return t;
}

/// Real drives without a loop: loop closure must accept nothing and change nothing.
void expectNoLoop(gpu::Context& ctx, const io::ScanSource& src, const Trajectory& with_loops,
                  const std::vector<loop::LoopEvent>& events) {
  for (const auto& e : events) {
    EXPECT_NE(e.kind, loop::LoopEvent::Kind::Confirmed)
        << "loop accepted at scan " << e.scan << " with " << e.candidate;
  }
  const Trajectory without = runDrive(ctx, src, nullptr, false);
  ASSERT_EQ(without.size(), with_loops.size());
  for (std::size_t i = 0; i < without.size(); ++i) {
    ASSERT_EQ(std::memcmp(without[i].T_world_sensor.data(), with_loops[i].T_world_sensor.data(),
                          16 * sizeof(double)),
              0)
        << "loop closure changed pose " << i;
  }
}

double angleDeg(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI; }

}  // namespace

TEST_F(GpuTest, SyntheticDriveIsTrackedToCentimetres) {
  // A courtyard drive at 5 m/s (0.5 m per scan) with a gentle turn: exact scans, exact poses.
  const auto scene = sim::AnalyticScene::courtyard();
  const SensorGeometry g;
  SumaPipeline suma(ctx(), PipelineConfig{});
  Eigen::Isometry3d truth0 = Eigen::Isometry3d::Identity();
  Trajectory tracked;
  for (int i = 0; i < 25; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-12.0 + 0.5 * i, -2.0 + 0.004 * i * i, 1.73);
    T.rotate(Eigen::AngleAxisd(0.008 * i, Eigen::Vector3d::UnitZ()));
    if (i == 0) truth0 = T;
    Scan scan = scene.renderPixelCentres(g, T, 120.0);
    scan.timestamp_s = 0.1 * i;
    const ScanResult r = suma.process(scan);
    ASSERT_NE(r.status, TrackingStatus::Lost) << "scan " << i;
    const Eigen::Isometry3d err = (truth0.inverse() * T).inverse() * r.T_world_sensor;
    EXPECT_LT(err.translation().norm(), 0.05) << "scan " << i;
    EXPECT_LT(angleDeg(err), 0.2) << "scan " << i;
    tracked.push_back({r.timestamp_s, r.T_world_sensor});
  }
  // Without a pose graph the end of the run changes nothing: finish() returns the tracked poses.
  const Trajectory final_poses = suma.finish(nullptr);
  ASSERT_EQ(final_poses.size(), tracked.size());
  for (std::size_t i = 0; i < tracked.size(); ++i) {
    EXPECT_EQ(final_poses[i].timestamp_s, tracked[i].timestamp_s) << "scan " << i;
    EXPECT_EQ(std::memcmp(final_poses[i].T_world_sensor.data(), tracked[i].T_world_sensor.data(),
                          16 * sizeof(double)),
              0)
        << "scan " << i;
  }
}

// Decision 119: a frame-to-model alignment with fewer inliers than odometry.weak_inlier_ratio of
// the valid pixels is checked against frame-to-frame, which replaces it only where more of its
// pixels agree. With the ratio above 1 every alignment of the courtyard drive is checked: the
// frame-to-model ones are the better supported, and the poses are those of the check off.
TEST_F(GpuTest, WeakAlignmentsAreKeptWhereFrameToFrameIsNoBetter) {
  const auto scene = sim::AnalyticScene::courtyard();
  const SensorGeometry g;
  std::vector<Trajectory> runs;
  for (const double weak : {0.0, 1.01}) {
    PipelineConfig config;
    config.odometry.weak_inlier_ratio = weak;
    SumaPipeline suma(ctx(), config);
    Trajectory t;
    for (int i = 0; i < 12; ++i) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(-12.0 + 0.5 * i, -2.0 + 0.004 * i * i, 1.73);
      T.rotate(Eigen::AngleAxisd(0.008 * i, Eigen::Vector3d::UnitZ()));
      Scan scan = scene.renderPixelCentres(g, T, 120.0);
      scan.timestamp_s = 0.1 * i;
      const ScanResult r = suma.process(scan);
      EXPECT_EQ(r.status, i == 0 ? TrackingStatus::Initialized : TrackingStatus::Tracking) << "scan " << i;
      t.push_back({r.timestamp_s, r.T_world_sensor});
    }
    runs.push_back(t);
  }
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(
        std::memcmp(runs[0][i].T_world_sensor.data(), runs[1][i].T_world_sensor.data(), 16 * sizeof(double)),
        0)
        << "scan " << i;
  }
}

// The viewers' map stream (decision 106): what takeNewSurfelCentres hands out, taken every third
// scan of a drive with compactions, is every live surfel created since the previous take (the map's
// own createdSince over all its slots), and an immediate second take is empty.
TEST_F(GpuTest, NewSurfelCentresAreTheSurfelsCreatedSinceTheLastTake) {
  const auto scene = sim::AnalyticScene::courtyard();
  const SensorGeometry g;
  PipelineConfig config;
  config.map.compact_every = 4;
  SumaPipeline suma(ctx(), config);
  std::uint32_t from = 0;
  std::size_t taken = 0;
  for (int i = 0; i < 12; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-12.0 + 0.8 * i, -2.0, 1.73);
    Scan scan = scene.renderPixelCentres(g, T, 120.0);
    scan.timestamp_s = 0.1 * i;
    suma.process(scan);
    if (i % 3 != 2) continue;
    const std::vector<Eigen::Vector3f> want = suma.map().createdSince(from, suma.map().size());
    const std::vector<Eigen::Vector3f> got = suma.takeNewSurfelCentres();
    ASSERT_EQ(got.size(), want.size()) << "scan " << i;
    for (std::size_t k = 0; k < got.size(); ++k)
      ASSERT_EQ(got[k], want[k]) << "scan " << i << " surfel " << k;
    EXPECT_TRUE(suma.takeNewSurfelCentres().empty()) << "scan " << i;
    from = suma.map().numPoses();
    taken += got.size();
  }
  EXPECT_GT(taken, 1000u);
}

TEST_F(GpuTest, KittiDrive0048Accuracy) {
  // The SLAM without GNSS factors: 0048's OXTS fixes are also its ground truth (the references
  // below), so an accuracy with them in the graph would be circular. runDrive gives the link no fixes
  // (suma run --no-gnss-factors; decision 88).
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = io::openSource(drive);
  std::vector<ScanResult> results;
  std::vector<loop::LoopEvent> events;
  const Trajectory est = runDrive(ctx(), *src, &results, true, &events);
  for (const ScanResult& r : results) EXPECT_NE(r.status, TrackingStatus::Lost) << "scan " << r.index;
  expectNoLoop(ctx(), *src, est, events);
  const auto gts = src->groundTruth();
  // The targets: no worse than the peer (KISS-ICP 1.3.0 on the same scans and references,
  // reproduced in docs/benchmarks.md): t_err 1.91 % (GPS) and 0.96 % (INS), r_err 1.79 deg/100 m.
  // Measured (decision 39): 1.86 % and 0.93 %, r_err 1.38.
  const double max_t[] = {1.91, 0.96};  // oxts_gps, oxts_ins
  for (std::size_t k = 0; k < gts.size(); ++k) {
    const auto m = eval::computeSegmentMetric(est, gts[k].poses, eval::SegmentOptions::shortDrives());
    SCOPED_TRACE(gts[k].name);
    EXPECT_LT(eval::SegmentMetric::percent(m.t_err), max_t[k]);
    EXPECT_LT(eval::SegmentMetric::degPer100m(m.r_err), 1.79);
    ::testing::Test::RecordProperty("t_err_percent_" + gts[k].name,
                                    std::to_string(eval::SegmentMetric::percent(m.t_err)));
  }
}

TEST_F(GpuTest, KittiDrive0052StoppedCarDoesNotDrift) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0052_sync");
  const auto src = io::openSource(drive);
  std::vector<ScanResult> results;
  std::vector<loop::LoopEvent> events;
  const Trajectory est = runDrive(ctx(), *src, &results, true, &events);
  expectNoLoop(ctx(), *src, est, events);
  double path = 0.0;
  for (std::size_t i = 1; i < est.size(); ++i) {
    ASSERT_TRUE(est[i].T_world_sensor.matrix().allFinite()) << "scan " << i;
    EXPECT_NE(results[i].status, TrackingStatus::Lost) << "scan " << i;
    path += (est[i].T_world_sensor.translation() - est[i - 1].T_world_sensor.translation()).norm();
  }
  // The data README: the car creeps ~6-8 m and stops (the peer measured 7.58 m).
  EXPECT_GT(path, 5.0);
  EXPECT_LT(path, 9.0);
  // The last 25 scans (2.5 s) are stopped: the estimate stays within 0.3 m and 1 degree.
  const Eigen::Isometry3d d = est[est.size() - 26].T_world_sensor.inverse() * est.back().T_world_sensor;
  EXPECT_LT(d.translation().norm(), 0.3);
  EXPECT_LT(angleDeg(d), 1.0);
}

TEST_F(GpuTest, TwoRunsGiveBitIdenticalPoses) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = io::openSource(drive);
  const Trajectory a = runDrive(ctx(), *src), b = runDrive(ctx(), *src);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(std::memcmp(a[i].T_world_sensor.matrix().data(), b[i].T_world_sensor.matrix().data(),
                          16 * sizeof(double)),
              0)
        << "scan " << i;
  }
}

}  // namespace suma::pipeline
