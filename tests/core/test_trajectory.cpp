// Poses at other times than their own (decision 113): exact where the times agree, interpolated between.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "suma/core/trajectory.hpp"

namespace suma {

namespace {

Trajectory line() {
  Trajectory t;
  for (int i = 0; i < 4; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1.0 * i, 0.1 * i * i, 0.0);
    T.rotate(Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ()));
    t.push_back({0.05 + 0.1 * i, T});
  }
  return t;
}

}  // namespace

TEST(PosesAtTimes, TheSameTimesGiveTheSamePosesBitForBit) {
  const Trajectory t = line();
  std::vector<double> times;
  for (const auto& p : t) times.push_back(p.timestamp_s);
  const Trajectory at = posesAtTimes(t, times);
  ASSERT_EQ(at.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(std::memcmp(at[i].T_world_sensor.data(), t[i].T_world_sensor.data(), 16 * sizeof(double)), 0)
        << i;
  }
}

TEST(PosesAtTimes, BetweenPosesInterpolatedOutsideTheNearestEnd) {
  const Trajectory t = line();
  const Trajectory at = posesAtTimes(t, {0.0, 0.1, 0.2, 0.3, 0.4});
  ASSERT_EQ(at.size(), 5u);
  EXPECT_TRUE(at[0].T_world_sensor.isApprox(t[0].T_world_sensor));  // before the first pose
  EXPECT_DOUBLE_EQ(at[0].timestamp_s, 0.0);
  // Half-way between poses 0 and 1: translation the mean, yaw the mean.
  EXPECT_TRUE(at[1].T_world_sensor.translation().isApprox(Eigen::Vector3d(0.5, 0.05, 0.0), 1e-12));
  EXPECT_NEAR(Eigen::AngleAxisd(at[1].T_world_sensor.linear()).angle(), 0.1, 1e-12);
  EXPECT_TRUE(at[3].T_world_sensor.translation().isApprox(Eigen::Vector3d(2.5, 0.65, 0.0), 1e-12));
  EXPECT_TRUE(at[4].T_world_sensor.isApprox(t[3].T_world_sensor));  // after the last pose
  EXPECT_TRUE(posesAtTimes({}, {0.0}).empty());
}

}  // namespace suma
