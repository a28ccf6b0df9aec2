#pragma once
// Host memory of the surfel map: surfels that left the active area, grouped by the scan that created
// them (pose_id), each group in its GPU order. Surfels stay in their creating frame, so a pose
// correction moves them too, with no rewrite. Iteration is by ascending pose_id: deterministic.
#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Geometry>

#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

class HostSurfelStore {
 public:
  using Surfel = shaders::glsl::Surfel;

  /// Appends surfels (any pose ids) to their pose's group, keeping their order.
  void add(const Surfel* surfels, std::size_t count);
  void add(const std::vector<Surfel>& surfels) { add(surfels.data(), surfels.size()); }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Surfel payload on the host (size() x 48 bytes).
  std::size_t bytes() const { return size_ * sizeof(Surfel); }
  /// Host memory held, including the groups' spare vector capacity.
  std::size_t reservedBytes() const;

  /// The groups, by ascending pose id (only non-empty ones).
  const std::map<std::uint32_t, std::vector<Surfel>>& groups() const { return groups_; }
  /// Removes and returns the group of `pose_id` (empty if none).
  std::vector<Surfel> take(std::uint32_t pose_id);
  /// Puts a group back (replacing it; used for the part of a group that did not return).
  void put(std::uint32_t pose_id, std::vector<Surfel> surfels);

  /// All host-held surfels, by ascending pose id, each group in order.
  std::vector<Surfel> all() const;

 private:
  std::map<std::uint32_t, std::vector<Surfel>> groups_;
  std::size_t size_ = 0;
};

/// Per pose id: 1 where the pose's position lies farther than `threshold_m` (3D distance) from
/// `sensor_position`, else 0 (the far flags the offload passes read).
std::vector<std::uint32_t> farPoseFlags(const std::vector<Eigen::Isometry3d>& poses,
                                        const Eigen::Vector3d& sensor_position, double threshold_m);

/// Whether the pose lies within `radius_m` (3D) of `sensor_position` (the return test).
inline bool withinRadius(const Eigen::Isometry3d& pose, const Eigen::Vector3d& sensor_position, double radius_m) {
  return (pose.translation() - sensor_position).squaredNorm() <= radius_m * radius_m;
}

}  // namespace suma::mapping
