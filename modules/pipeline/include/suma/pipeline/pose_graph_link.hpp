#pragma once
// The seam between odometry and the pose-graph optimiser (paper steps 1 and 4). The pipeline
// emits every scan's pose and its odometry edge, and takes corrected poses back at the start of
// the next scan; nothing else crosses. An in-process optimiser and one in another process (fed
// over LCM: pose_graph_edge_t out, corrected_poses_t in) implement the same interface. The edge
// type is suma::PoseGraphEdge (suma/core/pose_graph_edge.hpp), the one the loop closer and the graph use.
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/pose_graph_edge.hpp"

namespace suma::pipeline {

class PoseGraphLink {
 public:
  virtual ~PoseGraphLink() = default;
  /// A new scan and its odometry pose (T_world_scan).
  virtual void addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T_world_scan) = 0;
  virtual void addEdge(const PoseGraphEdge& edge) = 0;
  /// Poses the optimiser corrected since the last call (id, T_world_scan); empty when none.
  virtual std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() = 0;
};

}  // namespace suma::pipeline
