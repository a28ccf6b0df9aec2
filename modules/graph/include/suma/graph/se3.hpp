#pragma once
// SE(3) helpers of the pose graph. Twists are xi = (rho, phi): translation part first, rotation
// vector second, so that exp(xi^) = [exp(phi^), J_l(phi) rho; 0, 1]. Adjoints and Jacobians use
// the same order, which is the order of the edges' information matrices.
#include <Eigen/Geometry>

namespace suma::graph {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The skew-symmetric matrix of `v` (v^ w = v x w).
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// SO(3) exponential of a rotation vector.
Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi);

/// SO(3) logarithm: the rotation vector (angle in [0, pi]) of `R`, which must be a rotation.
Eigen::Vector3d so3Log(const Eigen::Matrix3d& R);

/// SE(3) exponential of the twist `xi` = (rho, phi).
Eigen::Isometry3d se3Exp(const Vector6d& xi);

/// SE(3) logarithm: the twist (rho, phi) with exp(xi^) = T.
Vector6d se3Log(const Eigen::Isometry3d& T);

/// Adjoint of `T` in the (rho, phi) order: T exp(xi^) T^-1 = exp((Ad_T xi)^), Ad_T = [R, t^ R; 0, R].
Matrix6d adjoint(const Eigen::Isometry3d& T);

/// Inverse of the SE(3) left Jacobian: Log(exp(d) exp(xi)) = xi + J_l^-1(xi) d + O(|d|^2).
/// The right Jacobian inverse is J_r^-1(xi) = J_l^-1(-xi).
Matrix6d leftJacobianInverse(const Vector6d& xi);

/// `T` with its rotation projected back onto SO(3) (products of many updates drift off it).
Eigen::Isometry3d orthonormalised(const Eigen::Isometry3d& T);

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
