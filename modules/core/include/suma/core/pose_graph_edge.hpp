#pragma once
// The one relative-pose constraint that crosses the pose-graph seam: the odometry and the loop
// closer produce it, the pipeline hands it to its PoseGraphLink, the graph optimises over it (and the
// multi-process deployment puts it on the wire as pose_graph_edge_t).
#include <cstdint>

#include <Eigen/Geometry>

#include "suma/core/se3.hpp"

namespace suma {

struct PoseGraphEdge {
  enum class Kind { Odometry, Loop };
  std::uint32_t from = 0, to = 0;
  Kind kind = Kind::Odometry;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();  ///< maps points of `to` into `from`
  /// 6x6 information, order (tx, ty, tz, rx, ry, rz), left perturbation of T_from_to:
  /// T_from_to = exp(xi^) T_true. Symmetric, positive semi-definite; may be rank-deficient or zero
  /// (then the edge constrains nothing).
  Matrix6d information = Matrix6d::Identity();
};

const char* toString(PoseGraphEdge::Kind kind);  ///< "odometry", "loop"

}  // namespace suma
