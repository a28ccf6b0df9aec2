#include "suma/pipeline/optimiser_link.hpp"

#include <Eigen/Eigenvalues>

namespace suma::pipeline {

OptimiserLink::OptimiserLink(const OptimiserLinkOptions& options)
    : options_(options), optimiser_(options.optimise) {}

void OptimiserLink::addPose(std::uint32_t id, double /*timestamp_s*/, const Eigen::Isometry3d& T_world_scan) {
  optimiser_.addPose(id, T_world_scan);
}

Matrix6d OptimiserLink::calibratedInformation(const Matrix6d& icp, double sigma_m) {
  const Eigen::Matrix3d Htt = 0.5 * (icp.topLeftCorner<3, 3>() + icp.topLeftCorner<3, 3>().transpose());
  const double lambda_max =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Htt, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  if (!(lambda_max > 0.0)) return Matrix6d::Zero();  // tracking lost: the edge constrains nothing
  const Matrix6d sym = 0.5 * (icp + icp.transpose());
  return sym / (lambda_max * sigma_m * sigma_m);
}

void OptimiserLink::addEdge(const PoseGraphEdge& edge) {
  PoseGraphEdge e = edge;
  e.information = calibratedInformation(edge.information, options_.edge_sigma_m);
  optimiser_.addEdge(e);
  if (edge.kind == PoseGraphEdge::Kind::Loop) {
    ++loop_edges_;
    optimiser_.requestOptimisation();
  }
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> OptimiserLink::takeCorrections() {
  return optimiser_.takeCorrections();
}

}  // namespace suma::pipeline
