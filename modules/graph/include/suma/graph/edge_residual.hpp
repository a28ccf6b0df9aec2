#pragma once
// The residual of one pose-graph edge and its Jacobians, on the core Lie-group toolkit
// (suma/core/se3.hpp: twists and information in the (rho, phi) order).
#include <Eigen/Geometry>

#include "suma/core/se3.hpp"

namespace suma::graph {

/// The residual of one edge and, when asked, its Jacobians w.r.t. a RIGHT perturbation of each
/// pose (T <- T exp(d^), d in the (rho, phi) order):
///   r = Log(T_from^-1 T_to Z^-1),
/// Z the measured T_from_to. r is the left-perturbation error of the measurement: the prediction
/// T_from^-1 T_to equals exp(r^) Z, which is the convention of the information matrices.
///   J_to   = J_r^-1(r) Ad_Z,
///   J_from = -J_l^-1(r) = -J_to Ad_(T_to^-1 T_from).
Vector6d edgeResidual(const Eigen::Isometry3d& T_from, const Eigen::Isometry3d& T_to,
                      const Eigen::Isometry3d& Z, Matrix6d* J_from = nullptr, Matrix6d* J_to = nullptr);

}  // namespace suma::graph
