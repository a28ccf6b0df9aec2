// KITTI and TUM trajectory files: exact round trips, the cam0 option, times.txt, and bad input.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "eval_test_util.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::io {
namespace {

using test::tempFile;
using test::writeTempFile;

/// Poses with rotations from random unit quaternions and translations with all 53 mantissa bits.
Trajectory randomTrajectory(std::size_t n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Trajectory t(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i].timestamp_s = 1317384506.0 + 0.1036 * static_cast<double>(i) + 1e-7 * u(rng);
    t[i].T_world_sensor.linear() =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    t[i].T_world_sensor.translation() = Eigen::Vector3d(1e3 * u(rng), 1e2 * u(rng), u(rng) / 3.0);
  }
  return t;
}

bool bitIdentical(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 16) == 0;
}

std::string kittiLine(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  std::string s;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) s += std::to_string(c < 3 ? R(r, c) : t[r]) + " ";
  }
  return s + "\n";
}

const std::string kIdentityLine = "1 0 0 0 0 1 0 0 0 0 1 0\n";

TEST(TrajectoryIo, KittiRoundTripIsBitExact) {
  const Trajectory t = randomTrajectory(500);
  const std::string path = tempFile("roundtrip_kitti.txt");
  writeKittiPoses(path, t);
  const Trajectory back = readKittiPoses(path);
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    ASSERT_TRUE(bitIdentical(back[i].T_world_sensor.matrix(), t[i].T_world_sensor.matrix())) << "pose " << i;
    EXPECT_EQ(back[i].timestamp_s, static_cast<double>(i));  // no times: the index
  }
}

// The real ground truth has 6-7 digits: reading re-orthonormalises it once; after that the file we
// write reads back bit for bit.
TEST(TrajectoryIo, KittiGroundTruthReadWriteReadIsBitExact) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory a = readKittiPoses(path);
  ASSERT_EQ(a.size(), 4541u);
  for (const auto& p : a) {
    ASSERT_LT(
        (p.T_world_sensor.linear() * p.T_world_sensor.linear().transpose() - Eigen::Matrix3d::Identity())
            .cwiseAbs()
            .maxCoeff(),
        1e-12);
  }
  const std::string copy = tempFile("kitti00_copy.txt");
  writeKittiPoses(copy, a);
  const Trajectory b = readKittiPoses(copy);
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_TRUE(bitIdentical(a[i].T_world_sensor.matrix(), b[i].T_world_sensor.matrix()));
}

// TUM keeps the rotation as a quaternion: timestamps and positions come back bit for bit, the
// rotation through R -> q -> R to within a few ulp (the two conversions round differently; measured
// at most 5 ulp of 1, 1.1e-15).
TEST(TrajectoryIo, TumRoundTrip) {
  const Trajectory t = randomTrajectory(500);
  const std::string path = tempFile("roundtrip.tum");
  writeTumTrajectory(path, t);
  const Trajectory back = readTumTrajectory(path);
  ASSERT_EQ(back.size(), t.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back[i].timestamp_s, t[i].timestamp_s);
    const Eigen::Vector3d a = back[i].T_world_sensor.translation(), b = t[i].T_world_sensor.translation();
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * 3), 0) << "pose " << i;
    worst = std::max(worst,
                     (back[i].T_world_sensor.linear() - t[i].T_world_sensor.linear()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 4e-15);
}

TEST(TrajectoryIo, KittiCam0FrameOption) {
  const Trajectory t = randomTrajectory(20);
  const Eigen::Isometry3d Tr = test::someRigidTransform();
  const std::string path = tempFile("cam0.txt");
  writeKittiPoses(path, t, {Tr});
  const Trajectory back = readKittiPoses(path);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Isometry3d expected = Tr * t[i].T_world_sensor * Tr.inverse();
    EXPECT_TRUE(back[i].T_world_sensor.matrix().isApprox(expected.matrix(), 1e-12)) << i;
    EXPECT_TRUE(veloToCam0(t[i].T_world_sensor, Tr).matrix().isApprox(expected.matrix(), 1e-15));
  }
}

TEST(TrajectoryIo, KittiTimes) {
  const std::string times = writeTempFile("times.txt", "0.000000e+00\n1.036000e-01\n2.072000e-01\n");
  const std::string poses = writeTempFile("three.txt", kIdentityLine + kIdentityLine + kIdentityLine);
  const Trajectory t = readKittiPoses(poses, readKittiTimes(times));
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[2].timestamp_s, 0.2072);
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(poses, std::vector<double>{0.0, 0.1}), poses, "3 poses but 2 times");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(poses, std::vector<double>{0.0, 0.1, 0.1}), "line 3",
                          "does not increase");
}

TEST(TrajectoryIo, DetectsTheFormatByColumns) {
  const std::string kitti = writeTempFile("detect_kitti.txt", kIdentityLine);
  const std::string tum = writeTempFile("detect.tum", "# comment\n\n0.5 1 2 3 0 0 0 1\n");
  EXPECT_EQ(detectTrajectoryFormat(kitti), TrajectoryFormat::kKitti);
  EXPECT_EQ(detectTrajectoryFormat(tum), TrajectoryFormat::kTum);
  const std::string seven = writeTempFile("detect7.txt", "1 2 3 4 5 6 7\n");
  SUMA_EXPECT_INPUT_ERROR(detectTrajectoryFormat(seven), seven, "line 1", "7 values", "neither KITTI");
  EXPECT_EQ(readTrajectory(tum, TrajectoryFormat::kTum).front().T_world_sensor.translation(),
            Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(parseFormatName("csv", "--format"), InputError);
}

// Rotations with 6 digits (as the KITTI files) are accepted and made exactly orthonormal.
TEST(TrajectoryIo, ReorthonormalisesNearlyOrthonormalRotations) {
  Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  R(0, 1) += 2e-4;
  const std::string path = writeTempFile("nearly.txt", kittiLine(R, Eigen::Vector3d(1, 2, 3)));
  const Eigen::Matrix3d back = readKittiPoses(path).front().T_world_sensor.linear();
  EXPECT_LT((back * back.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(back.determinant(), 1.0, 1e-14);
  EXPECT_LT((back - R).cwiseAbs().maxCoeff(), 3e-4);
}

// ---- bad input: each names the file and the line ----

TEST(TrajectoryIoBadInput, WrongNumberOfValues) {
  const std::string p =
      writeTempFile("short_line.txt", kIdentityLine + kIdentityLine + "1 0 0 0 0 1 0 0 0 0 1\n");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(p), p, "(frame 2)", "line 3", "expected 12 values", "got 11");
  const std::string t =
      writeTempFile("short_line.tum", "# t x y z qx qy qz qw\n0 1 2 3 0 0 0 1\n0.1 1 2 3 0 0 1\n");
  SUMA_EXPECT_INPUT_ERROR(readTumTrajectory(t), t, "line 3", "expected 8 values", "got 7");
}

TEST(TrajectoryIoBadInput, NonNumericValue) {
  const std::string p = writeTempFile("word.txt", kIdentityLine + "1 0 0 0 0 1 0 abc 0 0 1 0\n");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(p), p, "line 2", "value 8 'abc' is not a number");
  const std::string q = writeTempFile("suffix.txt", "1 0 0 0 0 1 0 0 0 0 1 0.5m\n");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(q), q, "line 1", "'0.5m' is not a number");
}

TEST(TrajectoryIoBadInput, NaNAndInf) {
  const std::string p = writeTempFile("nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(p), p, "line 1", "value 4 'nan' is NaN or Inf");
  const std::string t = writeTempFile("inf.tum", "0 1 2 inf 0 0 0 1\n");
  SUMA_EXPECT_INPUT_ERROR(readTumTrajectory(t), t, "line 1", "NaN or Inf");
}

TEST(TrajectoryIoBadInput, RotationNotOrthonormal) {
  const std::string p = writeTempFile("scaled_rot.txt", kIdentityLine + "1.01 0 0 0 0 1 0 0 0 0 1 0\n");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(p), p, "(frame 1)", "line 2", "not a rotation");
  const std::string m = writeTempFile("mirror.txt", "-1 0 0 0 0 1 0 0 0 0 1 0\n");  // orthonormal, det -1
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(m), m, "line 1", "not a rotation", "det = -1");
  const std::string q = writeTempFile("quat.tum", "0 1 2 3 0 0 0 1.01\n");
  SUMA_EXPECT_INPUT_ERROR(readTumTrajectory(q), q, "line 1", "quaternion norm");
}

TEST(TrajectoryIoBadInput, EmptyMissingAndGappedFiles) {
  const std::string e = writeTempFile("empty.txt", "");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(e), e, "empty file");
  const std::string c = writeTempFile("comments_only.tum", "# nothing\n\n");
  SUMA_EXPECT_INPUT_ERROR(readTumTrajectory(c), c, "empty file");
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses("/nonexistent/poses.txt"), "/nonexistent/poses.txt", "cannot open");
  SUMA_EXPECT_INPUT_ERROR(detectTrajectoryFormat(e), e, "empty file");
  const std::string g = writeTempFile("gap.txt", kIdentityLine + "\n" + kIdentityLine);
  SUMA_EXPECT_INPUT_ERROR(readKittiPoses(g), g, "line 2", "empty line");
  const std::string trailing = writeTempFile("trailing.txt", kIdentityLine + "\n\n");
  EXPECT_EQ(readKittiPoses(trailing).size(), 1u);
}

TEST(TrajectoryIoBadInput, TumTimestampsMustIncrease) {
  const std::string t = writeTempFile("backwards.tum", "1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  SUMA_EXPECT_INPUT_ERROR(readTumTrajectory(t), t, "line 2", "does not increase");
}

TEST(TrajectoryIoBadInput, UnwritablePath) {
  SUMA_EXPECT_INPUT_ERROR(writeKittiPoses("/nonexistent/dir/out.txt", randomTrajectory(2)),
                          "/nonexistent/dir/out.txt");
  SUMA_EXPECT_INPUT_ERROR(writeTumTrajectory("/nonexistent/dir/out.tum", randomTrajectory(2)), "cannot open");
}

}  // namespace
}  // namespace suma::io
