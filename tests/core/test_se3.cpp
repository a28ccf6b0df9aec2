// The Lie-group toolkit (suma/core/se3.hpp): exp/log round trips, agreement with Eigen's angle-axis,
// the adjoint, the left-Jacobian inverse against central differences, both sides of the Taylor
// series switch, and the re-orthonormalisation.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "random_se3.hpp"
#include "suma/core/se3.hpp"

namespace suma {

namespace {

using test::randomPose;
using test::randomTwist;

// A twist with a random direction, translation ~ 1 m and rotation angle exactly `angle`.
Vector6d twistWithAngle(std::mt19937& rng, double angle) {
  Vector6d xi = randomTwist(rng, 1.0, 1.0);
  xi.tail<3>() = xi.tail<3>().normalized() * angle;
  return xi;
}

Eigen::Matrix3d angleAxis(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  return a == 0.0 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

// J_l^-1(xi) by central differences of d -> Log(exp(d) exp(xi)).
Matrix6d numericLeftJacobianInverse(const Vector6d& xi, double h) {
  Matrix6d fd;
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d[k] = h;
    fd.col(k) = (se3Log(se3Exp(d) * se3Exp(xi)) - se3Log(se3Exp(-d) * se3Exp(xi))) / (2 * h);
  }
  return fd;
}

}  // namespace

TEST(Se3, SkewIsTheCrossProduct) {
  const Eigen::Vector3d v(0.3, -1.2, 2.5), w(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(v) * w - v.cross(w)).norm(), 1e-15);
  EXPECT_LT((skew(v) + skew(v).transpose()).norm(), 1e-15);
}

TEST(Se3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    // Angles from 1e-9 rad (the series branches) to ~3 rad.
    const double rot = std::pow(10.0, -9.0 + 9.5 * (trial % 20) / 19.0);
    Vector6d xi = randomTwist(rng, 3.0, 1.0);
    xi.tail<3>() = xi.tail<3>().normalized() * std::min(rot, 3.0);
    const Vector6d back = se3Log(se3Exp(xi));
    EXPECT_LT((back - xi).norm(), 1e-12 * std::max(1.0, xi.norm())) << "trial " << trial;
    // exp agrees with Eigen's angle-axis rotation.
    EXPECT_LT((se3Exp(xi).linear() - angleAxis(xi.tail<3>())).norm(), 1e-14);
    // so3 alone round-trips too.
    EXPECT_LT((so3Log(so3Exp(xi.tail<3>())) - xi.tail<3>()).norm(), 1e-12) << "trial " << trial;
  }
}

TEST(Se3, ExpOfSmallAndLargeTwists) {
  Vector6d xi;
  xi << 1.0, -2.0, 0.5, 0.0, 0.0, M_PI / 2;
  const Eigen::Isometry3d T = se3Exp(xi);
  EXPECT_NEAR(Eigen::AngleAxisd(T.linear()).angle(), M_PI / 2, 1e-12);
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // A pure rotation about z with translation along z: the screw moves exactly along z.
  xi << 0.0, 0.0, 3.0, 0.0, 0.0, 1.0;
  EXPECT_TRUE(se3Exp(xi).translation().isApprox(Eigen::Vector3d(0, 0, 3), 1e-12));
  xi.setZero();
  xi[0] = 1e-12;
  EXPECT_NEAR(se3Exp(xi).translation().x(), 1e-12, 1e-24);
  EXPECT_TRUE(se3Exp(Vector6d::Zero()).isApprox(Eigen::Isometry3d::Identity(), 0.0));
}

// Just below and just above kSe3SeriesAngle the series and the closed forms must agree to rounding,
// and each side must match an independent reference (Eigen's angle-axis; the round trip).
TEST(Se3, BothSidesOfTheSeriesSwitchAgree) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector6d dir = twistWithAngle(rng, 1.0);
    Vector6d below = dir, above = dir;
    below.tail<3>() *= kSe3SeriesAngle * (1.0 - 1e-9);
    above.tail<3>() *= kSe3SeriesAngle * (1.0 + 1e-9);
    const Eigen::Isometry3d Tb = se3Exp(below), Ta = se3Exp(above);
    // The two inputs differ by ~5e-11 rad: so do the outputs, whichever branch computed them.
    EXPECT_LT((Tb.matrix() - Ta.matrix()).norm(), 1e-9) << "trial " << trial;
    EXPECT_LT((Tb.linear() - angleAxis(below.tail<3>())).norm(), 1e-14) << "trial " << trial;
    EXPECT_LT((Ta.linear() - angleAxis(above.tail<3>())).norm(), 1e-14) << "trial " << trial;
    EXPECT_LT((se3Log(Tb) - below).norm(), 1e-13) << "trial " << trial;
    EXPECT_LT((se3Log(Ta) - above).norm(), 1e-13) << "trial " << trial;
    EXPECT_LT((leftJacobianInverse(below) - leftJacobianInverse(above)).norm(), 1e-9) << "trial " << trial;
  }
}

TEST(Se3, AdjointMovesTwistsThroughTransforms) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = randomPose(rng, 5.0, 1.0);
    const Vector6d xi = randomTwist(rng, 1.0, 0.5);
    const Eigen::Isometry3d lhs = T * se3Exp(xi) * T.inverse();
    const Eigen::Isometry3d rhs = se3Exp(adjoint(T) * xi);
    EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-12);
  }
}

// J_l^-1(xi) against central differences of d -> Log(exp(d) exp(xi)); step 1e-6, tolerance 1e-7
// (truncation ~h^2 |third derivative|, rounding ~1e-16 / h).
TEST(Se3, LeftJacobianInverseMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    Vector6d xi = randomTwist(rng, 2.0, 1.0);
    // Angles up to 2.5 rad (away from pi, where Log jumps), and small ones (the series branch).
    xi.tail<3>() = xi.tail<3>().normalized() * (trial % 5 == 0 ? 1e-3 : 2.5 * (trial + 1) / 50.0);
    EXPECT_LT((numericLeftJacobianInverse(xi, h) - leftJacobianInverse(xi)).cwiseAbs().maxCoeff(), 1e-7)
        << "trial " << trial;
  }
}

// The same on both sides of the series switch, and at zero rotation.
TEST(Se3, LeftJacobianInverseMatchesFiniteDifferencesAtTheSeriesSwitch) {
  std::mt19937 rng(6);
  const double h = 1e-6;
  for (const double angle : {0.0, 1e-8, kSe3SeriesAngle * 0.999, kSe3SeriesAngle * 1.001, 0.2}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Vector6d xi = twistWithAngle(rng, angle);
      EXPECT_LT((numericLeftJacobianInverse(xi, h) - leftJacobianInverse(xi)).cwiseAbs().maxCoeff(), 1e-7)
          << "angle " << angle << " trial " << trial;
    }
  }
}

TEST(Se3, OrthonormalisedProjectsOntoSo3AndKeepsTheTranslation) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Isometry3d T = randomPose(rng, 5.0, 1.0);
    const Eigen::Isometry3d exact = T;
    T.linear() += 1e-6 * Eigen::Matrix3d::Random();  // off SO(3)
    ASSERT_GT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-8);
    const Eigen::Isometry3d O = orthonormalised(T);
    EXPECT_LT((O.linear().transpose() * O.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(O.linear().determinant(), 1.0, 1e-14);
    EXPECT_LT((O.linear() - exact.linear()).norm(), 1e-5);
    EXPECT_EQ(O.translation(), T.translation());
  }
}

}  // namespace suma
