// Position priors (GNSS factors): they pull a drifting odometry chain onto the fixes, a multipath
// prior keeps little weight under the Cauchy kernel, and bad priors are refused.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/core/se3.hpp"
#include "suma/graph/background_optimiser.hpp"
#include "suma/graph/pose_graph.hpp"

namespace suma::graph {
namespace {

Eigen::Isometry3d poseAt(int i) {  // a 100 m arc, 1 m per pose
  const double a = 0.01 * i;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(100.0 * std::sin(a), 100.0 * (1.0 - std::cos(a)), 0.0);
  return T;
}

struct Chain {
  std::vector<Eigen::Isometry3d> truth, initial;
  PoseGraph graph;
};

/// Odometry edges with a 1 mrad/pose heading bias (1 sigma; drift of ~5 m over 100 poses), information of
/// 1 cm / 1 mrad; a prior on every 5th pose's lever arm point at its true position, 0.5 m sigma.
Chain drifting(int n, const Eigen::Vector3d& lever) {
  Chain c;
  for (int i = 0; i < n; ++i) c.truth.push_back(poseAt(i));
  c.initial.push_back(c.truth[0]);
  const Eigen::Isometry3d bias(Eigen::AngleAxisd(0.001, Eigen::Vector3d::UnitZ()));
  for (int i = 0; i + 1 < n; ++i) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(i);
    e.to = static_cast<std::uint32_t>(i + 1);
    e.T_from_to = c.truth[i].inverse() * c.truth[i + 1] * bias;
    Vector6d d;
    d << 1e4, 1e4, 1e4, 1e6, 1e6, 1e6;
    e.information = d.asDiagonal();
    c.initial.push_back(c.initial.back() * e.T_from_to);
  }
  for (int i = 0; i < n; ++i) c.graph.addPose(static_cast<std::uint32_t>(i), c.initial[i]);
  for (int i = 0; i + 1 < n; ++i) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(i);
    e.to = static_cast<std::uint32_t>(i + 1);
    e.T_from_to = c.initial[i].inverse() * c.initial[i + 1];
    Vector6d d;
    d << 1e4, 1e4, 1e4, 1e6, 1e6, 1e6;
    e.information = d.asDiagonal();
    c.graph.addEdge(e);
  }
  for (int i = 5; i < n; i += 5) {
    PositionPrior p;
    p.id = static_cast<std::uint32_t>(i);
    p.lever = lever;
    p.position = c.truth[i] * lever;
    p.information = Eigen::Matrix3d::Identity() / (0.5 * 0.5);
    c.graph.addPositionPrior(p);
  }
  return c;
}

double maxError(const PoseGraph& g, const std::vector<Eigen::Isometry3d>& truth) {
  double e = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    e = std::max(e, (g.pose(static_cast<std::uint32_t>(i)).translation() - truth[i].translation()).norm());
  return e;
}

TEST(PositionPriors, BendADriftingChainOntoTheFixes) {
  Chain c = drifting(101, Eigen::Vector3d(-0.8, 0.3, -0.8));
  const double before = maxError(c.graph, c.truth);
  ASSERT_GT(before, 4.0);
  const OptimiseResult r = c.graph.optimise();
  EXPECT_TRUE(r.converged) << toString(r.stop);
  EXPECT_LT(maxError(c.graph, c.truth), 0.3 * before) << "before " << before;  // 4.8 -> 1.2 m
  for (std::size_t k = 0; k < c.graph.positionPriors().size(); ++k) EXPECT_GT(c.graph.priorWeight(k), 0.5);
}

// Decision 110: priors whose frame is off from the chain's by a rigid move (the online frame estimated
// on a drifted chain). With the lowest pose held the chain bends around it; re-anchored, it is moved
// as a whole, and the lowest pose is given back where it was.
TEST(PositionPriors, ReanchoredTheChainMovesAsAWholeAndTheLowestPoseStays) {
  const int n = 101;
  const Eigen::Vector3d lever(-0.8, 0.3, -0.8);
  Eigen::Isometry3d frame_error = Eigen::Isometry3d::Identity();  // 2 m and 0.5 deg
  frame_error.linear() = Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  frame_error.translation() = Eigen::Vector3d(2.0, -1.0, 0.3);
  auto build = [&](PoseGraph& g) {
    for (int i = 0; i < n; ++i) g.addPose(static_cast<std::uint32_t>(i), poseAt(i));
    for (int i = 0; i + 1 < n; ++i) {
      PoseGraphEdge e;
      e.from = static_cast<std::uint32_t>(i);
      e.to = static_cast<std::uint32_t>(i + 1);
      e.T_from_to = poseAt(i).inverse() * poseAt(i + 1);  // exact
      Vector6d d;
      d << 1e4, 1e4, 1e4, 1e6, 1e6, 1e6;
      e.information = d.asDiagonal();
      g.addEdge(e);
    }
    for (int i = 0; i < n; i += 5) {
      PositionPrior p;
      p.id = static_cast<std::uint32_t>(i);
      p.lever = lever;
      p.position = frame_error * (poseAt(i) * lever);
      p.information = Eigen::Matrix3d::Identity() / (0.5 * 0.5);
      g.addPositionPrior(p);
    }
  };
  PoseGraph held, reanchored;
  build(held);
  build(reanchored);
  OptimiseOptions o;
  const OptimiseResult rh = held.optimise(o);
  o.reanchor_lowest = true;
  const OptimiseResult rr = reanchored.optimise(o);
  EXPECT_TRUE(rh.converged) << toString(rh.stop);
  EXPECT_TRUE(rr.converged) << toString(rr.stop);
  double bent = 0.0, shape = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto id = static_cast<std::uint32_t>(i);
    bent = std::max(bent, (held.pose(id).translation() - poseAt(i).translation()).norm());
    shape = std::max(shape, (reanchored.pose(id).translation() - poseAt(i).translation()).norm());
  }
  EXPECT_GT(bent, 0.5) << "held, the exact chain is deformed towards the moved priors";
  EXPECT_LT(shape, 1e-6) << "re-anchored, the exact chain keeps its shape and its place";
  EXPECT_TRUE(reanchored.pose(0).isApprox(poseAt(0), 1e-12));
  // The optimum's cost is the moved chain's: every prior met (the frame error absorbed).
  EXPECT_LT(rr.final_cost, 1e-6);
  EXPECT_GT(rh.final_cost, 1.0);
}

// The online path (issue 16): the same priors handed to the background optimiser bend the chain it
// holds; replacing them (each online GNSS estimate does) takes the old ones out.
TEST(PositionPriors, TheBackgroundOptimiserBendsItsChainOntoReplacedPriors) {
  Chain c = drifting(101, Eigen::Vector3d(-0.8, 0.3, -0.8));
  const double before = maxError(c.graph, c.truth);
  ASSERT_GT(before, 4.0);
  BackgroundOptimiser bg;
  for (const auto& [id, T] : c.graph.poses()) bg.addPose(id, T);
  for (const PoseGraphEdge& e : c.graph.edges()) bg.addEdge(e);
  // First priors 10 m off everywhere (a wrong frame), then the right ones: only the last set counts.
  std::vector<PositionPrior> wrong = c.graph.positionPriors();
  for (PositionPrior& p : wrong) p.position += Eigen::Vector3d(10.0, 0.0, 0.0);
  bg.setPositionPriors(wrong);
  bg.setPositionPriors(c.graph.positionPriors());
  EXPECT_EQ(bg.numPositionPriors(), c.graph.positionPriors().size());
  bg.requestOptimisation();
  bg.waitIdle();
  const auto corrected = bg.takeCorrections();
  ASSERT_EQ(corrected.size(), c.truth.size());
  double after = 0.0;
  for (const auto& [id, T] : corrected)
    after = std::max(after, (T.translation() - c.truth[id].translation()).norm());
  EXPECT_LT(after, 0.3 * before) << "before " << before;
  ASSERT_EQ(bg.lastPriorWeights().size(), c.graph.positionPriors().size());
  for (const double w : bg.lastPriorWeights()) EXPECT_GT(w, 0.5);
  // No priors any more: the next optimisation has only the odometry, which the bent chain violates
  // nowhere it can undo alone (the gauge holds pose 0): the chain returns to the odometry's shape.
  bg.setPositionPriors({});
  EXPECT_EQ(bg.numPositionPriors(), 0u);
  bg.requestOptimisation();
  bg.waitIdle();
  const auto odometry = bg.takeCorrections();
  EXPECT_GT((odometry.back().second.translation() - c.truth.back().translation()).norm(), 0.9 * before);
  PositionPrior unknown;
  unknown.id = 500;
  EXPECT_THROW(bg.setPositionPriors({unknown}), Error);
}

TEST(PositionPriors, AMultipathPriorKeepsLittleWeight) {
  Chain c = drifting(101, Eigen::Vector3d::Zero());
  PositionPrior bad;
  bad.id = 52;
  bad.position = c.truth[52].translation() + Eigen::Vector3d(20.0, -10.0, 0.0);
  bad.information = Eigen::Matrix3d::Identity() / (0.5 * 0.5);
  c.graph.addPositionPrior(bad);
  c.graph.optimise();
  EXPECT_LT(c.graph.priorWeight(c.graph.positionPriors().size() - 1), 0.05);
  EXPECT_LT((c.graph.pose(52).translation() - c.truth[52].translation()).norm(), 1.0);
}

TEST(PositionPriors, RefusesUnknownPosesAndBadInformation) {
  PoseGraph g;
  g.addPose(0, Eigen::Isometry3d::Identity());
  PositionPrior p;
  p.id = 7;
  EXPECT_THROW(g.addPositionPrior(p), Error);
  p.id = 0;
  p.information = -Eigen::Matrix3d::Identity();
  EXPECT_THROW(g.addPositionPrior(p), Error);
  p.information = Eigen::Matrix3d::Identity();
  p.position.x() = NAN;
  EXPECT_THROW(g.addPositionPrior(p), Error);
  OptimiseOptions o;
  o.prior_cauchy_c = 0.0;
  EXPECT_THROW(g.optimise(o), Error);
}

}  // namespace
}  // namespace suma::graph
