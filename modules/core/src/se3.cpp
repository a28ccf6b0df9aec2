#include "suma/core/se3.hpp"

#include <cmath>

namespace suma {

namespace {

constexpr double kSeriesAngle = kSe3SeriesAngle;

// The SO(3) left Jacobian J(phi) = I + b W + c W^2.
Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  double b, c;
  if (t < kSeriesAngle) {
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    c = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double s = std::sin(0.5 * t);
    b = 2.0 * s * s / t2;  // (1 - cos t) / t^2 without the cancellation
    c = (t - std::sin(t)) / (t2 * t);
  }
  const Eigen::Matrix3d W = skew(phi);
  return Eigen::Matrix3d::Identity() + b * W + c * W * W;
}

// Its inverse: I - W / 2 + d W^2, d = 1/t^2 - cot(t/2) / (2t).
Eigen::Matrix3d so3LeftJacobianInverse(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  double d;
  if (t < kSeriesAngle) {
    d = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0 + t2 * t2 * t2 / 1209600.0;
  } else {
    d = 1.0 / t2 - 1.0 / (2.0 * t * std::tan(0.5 * t));
  }
  const Eigen::Matrix3d W = skew(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * W + d * W * W;
}

// The coupling block Q(rho, phi) of the SE(3) left Jacobian [J, Q; 0, J] (Barfoot, "State
// Estimation for Robotics", eq. 7.86).
Eigen::Matrix3d se3Q(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  double c1, c2, c3;
  if (t < kSeriesAngle) {
    c1 = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
    c2 = 1.0 / 24.0 - t2 / 720.0 + t2 * t2 / 40320.0;
    c3 = 1.0 / 120.0 - t2 / 2520.0 + t2 * t2 / 120960.0;
  } else {
    const double s = std::sin(t), co = std::cos(t);
    c1 = (t - s) / (t2 * t);
    c2 = (t2 + 2.0 * co - 2.0) / (2.0 * t2 * t2);
    c3 = (2.0 * t - 3.0 * s + t * co) / (2.0 * t2 * t2 * t);
  }
  const Eigen::Matrix3d P = skew(rho), W = skew(phi);
  const Eigen::Matrix3d WP = W * P, PW = P * W, WPW = WP * W, WW = W * W;
  return 0.5 * P + c1 * (WP + PW + WPW) + c2 * (WW * P + P * WW - 3.0 * WPW) + c3 * (WPW * W + W * WPW);
}

}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  double a, b;
  if (t < kSeriesAngle) {
    a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0 - t2 * t2 * t2 / 5040.0;
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
  } else {
    const double s = std::sin(0.5 * t);
    a = std::sin(t) / t;
    b = 2.0 * s * s / t2;
  }
  const Eigen::Matrix3d W = skew(phi);
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d so3Log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the angle in [0, pi]
  const double n = q.vec().norm();
  // angle = 2 atan2(n, w); phi = angle * v / n, whose limit for n -> 0 is 2 v / w.
  const double scale = n < 1e-10 ? 2.0 / q.w() : 2.0 * std::atan2(n, q.w()) / n;
  return scale * q.vec();
}

Eigen::Isometry3d se3Exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3Exp(phi);
  T.translation() = so3LeftJacobian(phi) * rho;
  return T;
}

Vector6d se3Log(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d phi = so3Log(T.linear());
  Vector6d xi;
  xi.head<3>() = so3LeftJacobianInverse(phi) * T.translation();
  xi.tail<3>() = phi;
  return xi;
}

Matrix6d adjoint(const Eigen::Isometry3d& T) {
  Matrix6d A;
  const Eigen::Matrix3d R = T.linear();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = skew(T.translation()) * R;
  A.bottomLeftCorner<3, 3>().setZero();
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

Matrix6d leftJacobianInverse(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  const Eigen::Matrix3d Ji = so3LeftJacobianInverse(phi);
  Matrix6d J;
  J.topLeftCorner<3, 3>() = Ji;
  J.topRightCorner<3, 3>() = -Ji * se3Q(rho, phi) * Ji;
  J.bottomLeftCorner<3, 3>().setZero();
  J.bottomRightCorner<3, 3>() = Ji;
  return J;
}

Eigen::Isometry3d orthonormalised(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return out;
}

}  // namespace suma
