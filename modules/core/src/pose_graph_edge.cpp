#include "suma/core/pose_graph_edge.hpp"

namespace suma {

const char* toString(PoseGraphEdge::Kind kind) {
  switch (kind) {
    case PoseGraphEdge::Kind::Odometry:
      return "odometry";
    case PoseGraphEdge::Kind::Loop:
      return "loop";
  }
  return "?";
}

}  // namespace suma
