#pragma once
// The Lie-group toolkit of the project (SO(3), SE(3)), used by odometry, loop closure and the pose
// graph alike. Twists are xi = (rho, phi): translation part first, rotation vector second, so that
// exp(xi^) = [exp(phi^), J_l(phi) rho; 0, 1]. Adjoints and Jacobians use the same order, which is the
// order of the information matrices (tx, ty, tz, rx, ry, rz).
//
// Numerics: below kSe3SeriesAngle rad the closed forms lose digits to cancellation and their Taylor
// series are used instead (truncation below 1e-16 relative to the terms they multiply).
#include <Eigen/Geometry>

namespace suma {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Rotation angle (rad) below which exp, log and the Jacobians use their Taylor series.
constexpr double kSe3SeriesAngle = 0.05;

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

/// `T` with its rotation projected back onto SO(3) (products of many updates drift off it, and
/// Isometry3d::inverse() assumes an exact rotation: without this, errors grow exponentially).
Eigen::Isometry3d orthonormalised(const Eigen::Isometry3d& T);

}  // namespace suma
