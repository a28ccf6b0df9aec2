#include "suma/odometry/gauss_newton.hpp"

#include <Eigen/Eigenvalues>

#include "suma/shaders/layouts.h"

namespace suma::odometry {

void NormalEquations::add(const NormalEquations& o) {
  H += o.H;
  g += o.g;
  weighted_sq_error += o.weighted_sq_error;
  sq_error += o.sq_error;
  inliers += o.inliers;
  valid += o.valid;
  matched += o.matched;
}

NormalEquations sumPartials(const float* sums, std::size_t groups) {
  double acc[SUMA_ICP_SUMS] = {};
  for (std::size_t g = 0; g < groups; ++g) {
    for (int k = 0; k < SUMA_ICP_SUMS; ++k) acc[k] += static_cast<double>(sums[g * SUMA_ICP_SUMS + k]);
  }
  NormalEquations eq;
  int k = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) {
      eq.H(i, j) = acc[k];
      eq.H(j, i) = acc[k];
      ++k;
    }
  }
  for (int i = 0; i < 6; ++i) eq.g[i] = acc[21 + i];
  eq.weighted_sq_error = acc[27];
  eq.inliers = acc[28];
  eq.valid = acc[29];
  eq.sq_error = acc[30];
  eq.matched = acc[31];
  return eq;
}

Vector6d solveStep(const NormalEquations& eq) {
  if (eq.inliers < 6.0) return Vector6d::Zero();
  const Eigen::LDLT<Matrix6d> ldlt(eq.H);
  if (ldlt.info() != Eigen::Success) return Vector6d::Zero();
  Vector6d x = ldlt.solve(-eq.g);
  if (!x.allFinite()) return Vector6d::Zero();
  return x;
}

double conditionRatio(const NormalEquations& eq) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(eq.H, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  return ev[5] > 0.0 ? std::max(ev[0], 0.0) / ev[5] : 0.0;
}

}  // namespace suma::odometry
