#pragma once
// Poses over time. T_world_sensor maps points of the sensor frame into the world frame.
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace suma {

struct StampedPose {
  double timestamp_s = 0.0;
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
};

using Trajectory = std::vector<StampedPose>;

/// The pose at time t between a and b (a.timestamp_s <= t <= b.timestamp_s): translation linear,
/// rotation slerp; a's pose where the two times are equal.
Eigen::Isometry3d interpolatePose(const StampedPose& a, const StampedPose& b, double t);

/// The poses at `times` (sorted): a pose of the same time as it is, else interpolated between the
/// poses around it, or the nearest end pose's where a time lies outside them. For outputs with one
/// pose per scan at the scan's time when the poses are at other times (a deskewed sweep's middle,
/// decision 113); times equal to the poses' give the poses bit for bit.
Trajectory posesAtTimes(const Trajectory& poses, const std::vector<double>& times);

/// A named reference trajectory, one pose per scan of its source (velodyne frame).
struct GroundTruth {
  std::string name;         ///< short key, e.g. "oxts_gps", "oxts_ins", "kitti_poses"
  std::string description;  ///< one line for reports
  Trajectory poses;
};

}  // namespace suma
