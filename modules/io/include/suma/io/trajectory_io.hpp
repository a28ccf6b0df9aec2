#pragma once
// Trajectories in and out, in the two formats users feed to the KITTI devkit and to evo:
//
//   KITTI: one pose per line, the 3x4 matrix [R | t] row-major (12 numbers), no timestamp.
//   TUM:   `timestamp x y z qx qy qz qw` per line; '#' lines are comments.
//
// Writers print every double with 17 significant digits, so a write/read round trip gives back the
// same doubles (KITTI: bit-identical matrices; TUM: bit-identical timestamps and positions, the
// rotation through its quaternion to within a few ulp). Readers reject, with InputError naming the
// file and the line: a wrong number of values, a non-numeric value, NaN or Inf, a rotation that is
// not orthonormal (|R R^T - I| > 1e-3, or a reflection), a TUM quaternion whose norm is not within
// 1e-3 of 1, and an empty file. Rotations within 1e-3 (files with 6-7 digits) are re-orthonormalised
// to the nearest rotation; those already orthonormal to 1e-12 are kept as they are, which is what
// keeps round trips exact.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/trajectory.hpp"

namespace suma::io {

enum class TrajectoryFormat { kKitti, kTum };

/// "kitti" or "tum".
std::string formatName(TrajectoryFormat format);
/// Parses "kitti" / "tum"; anything else throws InputError naming `what`.
TrajectoryFormat parseFormatName(const std::string& name, const std::string& what);

struct KittiWriteOptions {
  /// Tr (KITTI calib `Tr`): maps velodyne points into cam0. When set, each pose is written in the
  /// cam0 frame, as the KITTI devkit expects: P_cam = Tr * P_velo * Tr^-1.
  std::optional<Eigen::Isometry3d> T_cam0_velo;
};

/// Writes a KITTI pose file (timestamps are not written). Throws InputError if it cannot write.
void writeKittiPoses(const std::string& path, const Trajectory& trajectory,
                     const KittiWriteOptions& options = {});

/// Writes a TUM trajectory file (quaternion with qw >= 0).
void writeTumTrajectory(const std::string& path, const Trajectory& trajectory);

/// Reads KITTI times.txt: one time in seconds per line.
std::vector<double> readKittiTimes(const std::string& path);

/// Reads a KITTI pose file. With `times` (one per pose, else InputError naming both counts), pose i
/// gets times[i]; without, its timestamp is its index i (in seconds).
Trajectory readKittiPoses(const std::string& path,
                          const std::optional<std::vector<double>>& times = std::nullopt);

/// Reads a TUM trajectory file (timestamps must not decrease).
Trajectory readTumTrajectory(const std::string& path);

/// Detects the format from the first data line: 12 values -> KITTI, 8 -> TUM; else InputError.
TrajectoryFormat detectTrajectoryFormat(const std::string& path);

/// Reads either format.
Trajectory readTrajectory(const std::string& path, TrajectoryFormat format);

/// P_cam = Tr * P_velo * Tr^-1: a velodyne-frame pose expressed as a cam0-frame pose.
Eigen::Isometry3d veloToCam0(const Eigen::Isometry3d& T_world_velo, const Eigen::Isometry3d& T_cam0_velo);

}  // namespace suma::io
