#include "suma/graph/edge_residual.hpp"

namespace suma::graph {

Vector6d edgeResidual(const Eigen::Isometry3d& T_from, const Eigen::Isometry3d& T_to,
                      const Eigen::Isometry3d& Z, Matrix6d* J_from, Matrix6d* J_to) {
  const Eigen::Isometry3d E = T_from.inverse(Eigen::Isometry) * T_to;
  const Vector6d r = se3Log(E * Z.inverse(Eigen::Isometry));
  if (J_from != nullptr || J_to != nullptr) {
    // T_to exp(d): E Z^-1 -> exp(r) Z exp(d) Z^-1 = exp(r) exp(Ad_Z d), so dr = J_r^-1(r) Ad_Z d.
    const Matrix6d Jt = leftJacobianInverse(-r) * adjoint(Z);
    // T_from exp(d): E Z^-1 -> exp(-d) exp(r), so dr = -J_l^-1(r) d = -J_to Ad_(E^-1) d.
    if (J_from != nullptr) *J_from = -Jt * adjoint(E.inverse(Eigen::Isometry));
    if (J_to != nullptr) *J_to = Jt;
  }
  return r;
}

}  // namespace suma::graph
