// Paper step 4: loop-closure candidates, the composed view, and whole drives through the simulator
// with exact ground truth: true loops are found and close the drift; an aliasing city gives no
// false loop.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/eval/ate.hpp"
#include "suma/eval/loop_truth.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/loop/candidate_search.hpp"
#include "suma/loop/compose_pass.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/routes.hpp"

namespace suma::loop {
namespace {

using pipeline::PipelineConfig;
using pipeline::SumaPipeline;
using test::GpuTest;

double angleDeg(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.linear()).angle() * 180.0 / M_PI; }

Eigen::Isometry3d at(double x, double y) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

TEST(CandidateSearch, GatesByDistanceAgeAndTravel) {
  LoopConfig c;  // 50 m, 100 scans, 50 m of travel
  CandidateSearch s(c);
  // Out along x at 1 m per scan for 150 scans, then back along y = 10.
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 150; ++i) poses.push_back(at(i, 0.0));
  for (int i = 0; i < 150; ++i) poses.push_back(at(149.0 - i, 10.0));
  const auto pose_of = [&](std::uint32_t id) -> const Eigen::Isometry3d& { return poses[id]; };
  for (std::uint32_t i = 0; i < poses.size(); ++i) s.addScan(i, i == 0 ? 0.0 : 1.0);
  EXPECT_DOUBLE_EQ(s.travelled(299), 299.0);
  // Scan 99 is too young to have candidates (nothing is 100 scans old).
  EXPECT_FALSE(s.nearest(99, poses[99].translation(), pose_of));
  // Scan 160 at x = 139 on the way back: scans within 50 m on the way out are 89..149, but only
  // those left more than 50 m of travel and 100 scans ago count: ids < 60 (age), < 110 (travel).
  auto c160 = s.nearest(160, poses[160].translation(), pose_of);
  EXPECT_FALSE(c160) << "scan " << *c160 << " is within 50 m but not old enough";
  // Scan 250 at x = 49: the nearest eligible old scan is 49 (10 m away), eligible ids < 151.
  auto c250 = s.nearest(250, poses[250].translation(), pose_of);
  ASSERT_TRUE(c250);
  EXPECT_EQ(*c250, 49u);
  // The radius: a position 60 m from every old pose has no candidate.
  EXPECT_FALSE(s.nearest(250, Eigen::Vector3d(49.0, 70.0, 0.0), pose_of));
}

TEST_F(GpuTest, ComposePassFillsGapsOfTheNewViewFromTheOld) {
  const std::uint32_t n = 5000;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto random = [&](float valid_fraction) {
    std::vector<Eigen::Vector4f> v(n);
    for (auto& x : v)
      x = Eigen::Vector4f(u(rng), u(rng), u(rng), (u(rng) + 1.0f) * 0.5f < valid_fraction ? 1.0f : 0.0f);
    return v;
  };
  const auto av = random(0.6f), an = random(0.9f), iv = random(0.5f), in = random(0.5f);
  auto upload = [&](const std::vector<Eigen::Vector4f>& v) {
    auto b =
        std::make_unique<gpu::Buffer>(ctx(), VkDeviceSize{n} * 16, gpu::MemoryUsage::DeviceLocal, "test");
    b->upload(v.data(), VkDeviceSize{n} * 16);
    return b;
  };
  auto bav = upload(av), ban = upload(an), biv = upload(iv), bin = upload(in);
  gpu::Buffer cv(ctx(), VkDeviceSize{n} * 16, gpu::MemoryUsage::DeviceLocal, "cv"),
      cn(ctx(), VkDeviceSize{n} * 16, gpu::MemoryUsage::DeviceLocal, "cn");
  ComposePass pass(ctx());
  gpu::CommandBuffer cmd(ctx());
  cmd.begin();
  pass.record(cmd, *bav, *ban, *biv, *bin, cv, cn, n);
  cmd.barrier();
  cmd.end();
  cmd.submitAndWait();
  std::vector<Eigen::Vector4f> out_v(n), out_n(n);
  cv.download(out_v.data(), VkDeviceSize{n} * 16);
  cn.download(out_n.data(), VkDeviceSize{n} * 16);
  std::size_t from_old = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const bool new_valid = av[i].w() > 0.0f && an[i].w() > 0.0f;
    from_old += !new_valid;
    ASSERT_EQ(out_v[i], new_valid ? av[i] : iv[i]) << "pixel " << i;
    ASSERT_EQ(out_n[i], new_valid ? an[i] : in[i]) << "pixel " << i;
  }
  EXPECT_GT(from_old, n / 4);
  EXPECT_LT(from_old, 3 * n / 4);
}

/// A simulated drive through `route` in a city, with loop closure and the background pose graph.
struct DriveResult {
  Trajectory truth, final_estimate, odometry_chain;
  std::vector<LoopEvent> events;
  std::vector<PoseGraphEdge> loop_edges;
  std::size_t optimisations = 0;
};

/// Records the loop edges that cross the seam, and forwards everything to the optimiser.
class RecordingLink : public pipeline::PoseGraphLink {
 public:
  void addPose(std::uint32_t id, double t, const Eigen::Isometry3d& T) override { link.addPose(id, t, T); }
  void addEdge(const PoseGraphEdge& e) override {
    if (e.kind == PoseGraphEdge::Kind::Loop)
      loops.push_back(e);
    else
      odometry.push_back(e);
    link.addEdge(e);
  }
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override {
    return link.takeCorrections();
  }
  pipeline::OptimiserLink link;
  std::vector<PoseGraphEdge> loops, odometry;
};

DriveResult drive(const gpu::Context& ctx, const std::string& route, const sim::CityOptions& city_in,
                  double speed, std::size_t scans) {
  sim::CityOptions city = city_in;
  sim::RouteOptions ro;
  ro.speed_mps = speed;
  ro.scans = scans;
  const Trajectory poses = sim::sampleRoute(sim::builtinWaypoints(route, city.pitch()), city.ground, ro);
  const sim::LidarModel model = sim::LidarModel::preset("kitti_hdl64");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : poses) {
    lo = lo.cwiseMin(p.T_world_sensor.translation().head<2>());
    hi = hi.cwiseMax(p.T_world_sensor.translation().head<2>());
  }
  city.area = Eigen::Vector4d(lo.x() - 90, lo.y() - 90, hi.x() + 90, hi.y() + 90);
  const sim::Scene scene = sim::generateCity(city);

  SumaPipeline suma(ctx, PipelineConfig{});
  RecordingLink link;
  suma.setPoseGraphLink(&link);
  DriveResult out;
  const Eigen::Isometry3d T0_inv = poses.front().T_world_sensor.inverse();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    sim::ScanOptions so;
    so.scan_index = i;
    Scan scan = sim::simulateScan(scene, model, poses[i].T_world_sensor, so);
    scan.timestamp_s = poses[i].timestamp_s;
    const auto r = suma.process(scan);
    EXPECT_NE(r.status, pipeline::TrackingStatus::Lost) << "scan " << i;
    out.truth.push_back({poses[i].timestamp_s, T0_inv * poses[i].T_world_sensor});
  }
  const Trajectory final_estimate = suma.finish(&link.link);
  Eigen::Isometry3d chain = Eigen::Isometry3d::Identity();
  out.odometry_chain.push_back({out.truth[0].timestamp_s, chain});
  for (const auto& e : link.odometry) {
    chain = chain * e.T_from_to;
    out.odometry_chain.push_back({out.truth[e.to].timestamp_s, chain});
  }
  for (std::uint32_t i = 0; i < poses.size(); ++i)
    out.final_estimate.push_back({out.truth[i].timestamp_s, final_estimate[i].T_world_sensor});
  out.events = suma.loopEvents();
  out.loop_edges = link.loops;
  out.optimisations = link.link.optimiser().stats().optimisations;
  return out;
}

/// Every loop edge agrees with the ground truth (else it is a false loop).
void expectTrueLoops(const DriveResult& d, double max_m, double max_deg) {
  for (const auto& e : d.loop_edges) {
    const Eigen::Isometry3d err = eval::relativePoseError(d.truth, e.from, e.to, e.T_from_to);
    EXPECT_LT(err.translation().norm(), max_m) << "false loop " << e.from << " -> " << e.to;
    EXPECT_LT(angleDeg(err), max_deg) << "false loop " << e.from << " -> " << e.to;
  }
}

std::size_t count(const DriveResult& d, LoopEvent::Kind k) {
  std::size_t n = 0;
  for (const auto& e : d.events) n += e.kind == k;
  return n;
}

/// Decision 111: no scan pays for more than one old-map render and one alignment (a detection's
/// guesses and its map-based criterion go to the following scans).
void expectBoundedLoopScans(const DriveResult& d) {
  for (const auto& e : d.events) {
    EXPECT_LE(e.cost.renders, 1u) << "scan " << e.scan << " (" << e.stage << ")";
    EXPECT_LE(e.cost.alignments, 1u) << "scan " << e.scan << " (" << e.stage << ")";
    EXPECT_LE(e.cost.renders + e.cost.reused_views, 1u) << "scan " << e.scan;
  }
}

void printEvents(const DriveResult& d) {
  for (const auto& e : d.events) {
    std::printf(
        "  scan %u candidate %u %s %s (%s guess; %u render, %u reused, %u alignment): inliers %.2f rms "
        "%.3f correction %.2f m %s\n",
        e.scan, e.candidate, e.stage.c_str(), toString(e.kind), toString(e.scores.guess), e.cost.renders,
        e.cost.reused_views, e.cost.alignments, e.scores.inlier_ratio, e.scores.rms_m, e.scores.correction_m,
        e.reason.c_str());
  }
}

TEST_F(GpuTest, BlockDriveClosesItsLoopAndTheDrift) {
  // One 60 m block at 12 m/s: a lap is ~230 scans; 330 scans drive 100 scans of it again.
  const DriveResult d = drive(ctx(), "block", sim::CityOptions{}, 12.0, 330);
  printEvents(d);
  ASSERT_GE(count(d, LoopEvent::Kind::Confirmed), 1u) << "the revisit must be found";
  ASSERT_GE(d.loop_edges.size(), 5u);
  expectTrueLoops(d, 0.15, 0.5);
  EXPECT_GE(d.optimisations, 1u);
  const double ate_odometry = eval::computeAte(d.odometry_chain, d.truth).rmse_m;
  const double ate_slam = eval::computeAte(d.final_estimate, d.truth).rmse_m;
  // Across the seam (each loop edge's two scans, a lap apart), the error of their relative pose.
  const auto seam = [&](const Trajectory& est) {
    double worst = 0;
    for (const auto& e : d.loop_edges) {
      const Eigen::Isometry3d rel = est[e.from].T_world_sensor.inverse() * est[e.to].T_world_sensor;
      worst = std::max(worst, eval::relativePoseError(d.truth, e.from, e.to, rel).translation().norm());
    }
    return worst;
  };
  const double seam_odometry = seam(d.odometry_chain), seam_slam = seam(d.final_estimate);
  std::printf(
      "block drive: ATE odometry %.3f m, with loop closure %.3f m; %zu loop edges; seam %.3f -> %.3f m\n",
      ate_odometry, ate_slam, d.loop_edges.size(), seam_odometry, seam_slam);
  // What loop closure closes is the seam: the odometry carries a lap's drift into it (0.176 m
  // measured at decision 118), the closed graph the loop edges' own error (0.021 m). Over the whole
  // drive the ATE improves less (0.075 -> 0.039 m): most of it is the first lap, which no loop
  // corrects.
  EXPECT_LT(seam_slam, 0.35 * seam_odometry);
  EXPECT_LT(ate_slam, 0.75 * ate_odometry);
  expectBoundedLoopScans(d);
}

TEST_F(GpuTest, AliasingCityGivesNoFalseLoop) {
  // Identical 30 m blocks, streets 42 m apart (under the 50 m search radius): the way back along
  // the parallel street looks like the way out. 320 scans at 12 m/s: out along 4 blocks, across, and
  // back along the parallel street; only loops that disagree with the ground truth fail.
  sim::CityOptions city;
  city.block_m = 30.0;
  city.street_m = 12.0;
  city.identical_blocks = true;
  const DriveResult d = drive(ctx(), "ladder", city, 12.0, 320);
  printEvents(d);
  EXPECT_GE(count(d, LoopEvent::Kind::Rejected) + count(d, LoopEvent::Kind::Confirmed), 3u)
      << "the drive must offer candidates, or the test tests nothing";
  expectTrueLoops(d, 0.3, 1.0);
  expectBoundedLoopScans(d);
}

}  // namespace
}  // namespace suma::loop
