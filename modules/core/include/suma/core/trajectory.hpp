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

/// A named reference trajectory, one pose per scan of its source (velodyne frame).
struct GroundTruth {
  std::string name;         ///< short key, e.g. "oxts_gps", "oxts_ins", "kitti_poses"
  std::string description;  ///< one line for reports
  Trajectory poses;
};

}  // namespace suma
