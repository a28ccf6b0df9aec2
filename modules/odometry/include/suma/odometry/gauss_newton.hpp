#pragma once
// Host side of the Gauss-Newton step: sum the GPU's per-workgroup partial sums in double (fixed
// order: deterministic), solve the 6x6 system, apply the update on SE(3).
#include <cstddef>

#include <Eigen/Geometry>

namespace suma::odometry {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The normal equations of one linearisation: H = J^T W J, g = J^T W r, with statistics.
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double weighted_sq_error = 0.0;  ///< sum of w r^2
  double sq_error = 0.0;           ///< sum of r^2 over inliers
  double inliers = 0.0;            ///< accepted pairs
  double valid = 0.0;              ///< data pixels with vertex and normal
  double matched = 0.0;            ///< valid data pixels that project onto a valid model pixel
  void add(const NormalEquations& o);
};

/// Sums `groups` blocks of SUMA_ICP_SUMS floats (layout of shaders/odometry/icp.comp).
NormalEquations sumPartials(const float* sums, std::size_t groups);

/// exp of a twist xi = (t, w) (translation first, rotation vector second) as a rigid transform.
Eigen::Isometry3d se3Exp(const Vector6d& xi);

/// `T` with its rotation projected back onto SO(3) (products of many updates drift off it, and
/// Isometry3d::inverse() assumes an exact rotation: without this, errors grow exponentially).
Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T);

/// The Gauss-Newton step: solves H xi = -g (LDLT); zero when H is singular.
Vector6d solveStep(const NormalEquations& eq);

/// Smallest over largest eigenvalue of H (0 when H is zero): small means a degenerate geometry.
double conditionRatio(const NormalEquations& eq);

}  // namespace suma::odometry
