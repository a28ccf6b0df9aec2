#pragma once
// Random twists and poses for the SE(3) and pose-graph tests (translation and rotation scales apart).
#include <random>

#include "suma/core/se3.hpp"

namespace suma::test {

/// A twist (rho, phi) with N(0, trans^2) translation and N(0, rot^2) rotation-vector components.
inline Vector6d randomTwist(std::mt19937& rng, double trans, double rot) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int k = 0; k < 3; ++k) xi[k] = trans * n(rng);
  for (int k = 3; k < 6; ++k) xi[k] = rot * n(rng);
  return xi;
}

/// exp of randomTwist(rng, trans, rot).
inline Eigen::Isometry3d randomPose(std::mt19937& rng, double trans, double rot) {
  return se3Exp(randomTwist(rng, trans, rot));
}

}  // namespace suma::test
