#pragma once
// Helpers of the eval and trajectory I/O tests: the real KITTI ground-truth poses, synthetic
// trajectories, temporary files.
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/core/trajectory.hpp"
#include "test_data.hpp"

namespace suma::test {

/// Path of testdata/kitti_odometry_poses/<seq>.txt, or "" if absent.
inline std::string kittiOdometryPoses(const std::string& seq) {
  const std::filesystem::path p =
      std::filesystem::path(testDataDir()) / "kitti_odometry_poses" / (seq + ".txt");
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) ? p.string() : std::string();
}

/// A file in the test's temporary directory.
inline std::string tempFile(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / ("suma_eval_" + name)).string();
}

inline std::string writeTempFile(const std::string& name, const std::string& text) {
  const std::string path = tempFile(name);
  std::ofstream(path) << text;
  return path;
}

/// n poses along x, `step_m` apart, identity rotations, 10 Hz timestamps.
inline Trajectory straightLine(std::size_t n, double step_m) {
  Trajectory t(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i].timestamp_s = 0.1 * static_cast<double>(i);
    t[i].T_world_sensor.translation() = Eigen::Vector3d(step_m * static_cast<double>(i), 0, 0);
  }
  return t;
}

/// Every position multiplied by `s` (so every relative translation is scaled by s).
inline Trajectory scaledPositions(Trajectory t, double s) {
  for (auto& p : t) p.T_world_sensor.translation() *= s;
  return t;
}

/// Every pose moved by T (a change of world frame): T * P.
inline Trajectory transformed(Trajectory t, const Eigen::Isometry3d& T) {
  for (auto& p : t) p.T_world_sensor = T * p.T_world_sensor;
  return t;
}

inline Eigen::Isometry3d someRigidTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() = Eigen::Vector3d(120.5, -43.25, 7.0);
  return T;
}

}  // namespace suma::test

/// Sets `var` to the path of KITTI odometry ground-truth sequence `seq`, or skips (locally) / fails
/// (CI) the current test.
// NOLINTBEGIN(bugprone-macro-parentheses): `var` is the name of the variable the macro declares
#define SUMA_REQUIRE_KITTI_POSES(var, seq)                                                          \
  const std::string var = ::suma::test::kittiOdometryPoses(seq);                                    \
  if (var.empty()) {                                                                                \
    const std::string why_ = std::string("KITTI odometry poses ") + seq + ".txt not found under " + \
                             ::suma::test::testDataDir() +                                          \
                             "/kitti_odometry_poses (put kitti_odometry_poses_00-10.tar.xz in "     \
                             "../shared/data or set SUMA_DATA_DIR, then rerun)";                    \
    if (::suma::test::inCi()) FAIL() << why_ << "; CI=true, so this is a failure";                  \
    GTEST_SKIP() << why_;                                                                           \
  }
// NOLINTEND(bugprone-macro-parentheses)

/// Expects `stmt` to throw suma::InputError whose message contains each of the strings.
#define SUMA_EXPECT_INPUT_ERROR(stmt, ...)                                            \
  do {                                                                                \
    try {                                                                             \
      stmt;                                                                           \
      ADD_FAILURE() << "no InputError from " #stmt;                                   \
    } catch (const ::suma::InputError& e_) {                                          \
      for (const std::string& s_ : std::initializer_list<std::string>{__VA_ARGS__}) { \
        EXPECT_NE(std::string(e_.what()).find(s_), std::string::npos)                 \
            << "'" << s_ << "' not in: " << e_.what();                                \
      }                                                                               \
    }                                                                                 \
  } while (0)
