// The seam to the pose-graph optimiser: every scan's pose and odometry edge go out, corrected
// poses come back and move the map; tracking continues from the corrected poses.
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::pipeline {

namespace {

using test::GpuTest;

// An optimiser stand-in that records what it receives and, once asked, returns every pose so far
// moved by `shift` (as if a loop closure had found the whole trajectory displaced).
class RecordingLink : public PoseGraphLink {
 public:
  void addPose(std::uint32_t id, double, const Eigen::Isometry3d& T) override {
    ASSERT_EQ(id, poses.size());
    poses.push_back(T);
  }
  void addEdge(const PoseGraphEdge& e) override { edges.push_back(e); }
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override {
    std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
    if (!correct_now) return out;
    correct_now = false;
    for (std::uint32_t i = 0; i < poses.size(); ++i) out.emplace_back(i, shift * poses[i]);
    return out;
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;
  bool correct_now = false;
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d truthAt(int i) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-12.0 + 0.5 * i, -2.0, 1.73);
  T.rotate(Eigen::AngleAxisd(0.005 * i, Eigen::Vector3d::UnitZ()));
  return T;
}

}  // namespace

TEST_F(GpuTest, OdometryEdgesOutCorrectionsIn) {
  const auto scene = sim::AnalyticScene::courtyard();
  const SensorGeometry g;
  SumaPipeline suma(ctx(), PipelineConfig{});
  RecordingLink link;
  suma.setPoseGraphLink(&link);
  link.shift.translation() = Eigen::Vector3d(2.0, 0.0, 0.0);
  const Eigen::Isometry3d first_inv = truthAt(0).inverse();
  for (int i = 0; i < 20; ++i) {
    if (i == 10) link.correct_now = true;  // applied at the start of scan 10
    Scan scan = scene.renderPixelCentres(g, truthAt(i), 120.0);
    scan.timestamp_s = 0.1 * i;
    const ScanResult r = suma.process(scan);
    const Eigen::Isometry3d expected =
        (i >= 10 ? link.shift : Eigen::Isometry3d::Identity()) * first_inv * truthAt(i);
    EXPECT_LT((r.T_world_sensor.translation() - expected.translation()).norm(), 0.05) << "scan " << i;
    if (i == 9) {
      // Before the correction, the map pose of scan 5 is the odometry's.
      EXPECT_TRUE(suma.map().pose(5).isApprox(link.poses[5], 1e-12));
    }
  }
  // The map moved with the correction: the pose of scan 5 is the shifted one.
  EXPECT_LT((suma.map().pose(5).translation() - (link.shift * link.poses[5]).translation()).norm(), 1e-9);
  ASSERT_EQ(link.poses.size(), 20u);
  ASSERT_EQ(link.edges.size(), 19u);
  for (const PoseGraphEdge& e : link.edges) {
    EXPECT_EQ(e.to, e.from + 1);
    EXPECT_EQ(e.kind, PoseGraphEdge::Kind::Odometry);
    if (e.to == 10) continue;  // the edge into the scan where the correction arrived
    // Each edge is the odometry increment between the poses sent for its scans.
    const Eigen::Isometry3d rel = link.poses[e.from].inverse() * link.poses[e.to];
    EXPECT_LT((rel.translation() - e.T_from_to.translation()).norm(), 1e-6) << e.from;
    if (e.from >= 1) {
      const Eigen::SelfAdjointEigenSolver<Matrix6d> es(e.information);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "information of a tracked scan is positive definite";
    }
  }
}

}  // namespace suma::pipeline
