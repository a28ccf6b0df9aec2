#pragma once
// The in-process side of the pose-graph seam: PoseGraphLink over graph::BackgroundOptimiser. Every
// loop edge asks for an optimisation on the optimiser's thread; tracking never waits for it.
// A process boundary goes here later: the same calls become pose_graph_edge_t out and
// corrected_poses_t in over LCM.
#include <cstdint>
#include <utility>
#include <vector>

#include "suma/graph/background_optimiser.hpp"
#include "suma/pipeline/pose_graph_link.hpp"

namespace suma::pipeline {

struct OptimiserLinkOptions {
  graph::OptimiseOptions optimise;
  /// ICP's J^T W J has the right shape (weak along degenerate directions) but no calibrated scale;
  /// every edge's information is scaled so that its best-determined translation direction has this
  /// standard deviation (metres). Rotations follow from the shape (about sigma / scene radius).
  double edge_sigma_m = 0.02;
};

class OptimiserLink : public PoseGraphLink {
 public:
  explicit OptimiserLink(const OptimiserLinkOptions& options = {});

  void addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T_world_scan) override;
  void addEdge(const PoseGraphEdge& edge) override;
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override;

  /// Blocks until the optimiser is idle (the end of a run).
  void waitIdle() { optimiser_.waitIdle(); }
  /// One more optimisation over everything added (the end of a run, or a restarted graph process).
  void requestOptimisation() { optimiser_.requestOptimisation(); }
  const graph::BackgroundOptimiser& optimiser() const { return optimiser_; }
  std::size_t loopEdges() const { return loop_edges_; }

  /// The information the graph gets for an edge with ICP information `icp` (see edge_sigma_m).
  static Matrix6d calibratedInformation(const Matrix6d& icp, double sigma_m);

 private:
  OptimiserLinkOptions options_;
  graph::BackgroundOptimiser optimiser_;
  std::size_t loop_edges_ = 0;
};

}  // namespace suma::pipeline
