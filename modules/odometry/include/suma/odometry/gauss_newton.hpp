#pragma once
// Host side of the Gauss-Newton step: sum the GPU's per-workgroup partial sums in double (fixed
// order: deterministic), solve the 6x6 system. The update on SE(3) uses suma/core/se3.hpp.
#include <cstddef>

#include <Eigen/Geometry>

#include "suma/core/se3.hpp"

namespace suma::odometry {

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

/// The Gauss-Newton step: solves H xi = -g (LDLT); zero when H is singular.
Vector6d solveStep(const NormalEquations& eq);

/// Smallest over largest eigenvalue of H (0 when H is zero): small means a degenerate geometry.
double conditionRatio(const NormalEquations& eq);

}  // namespace suma::odometry
