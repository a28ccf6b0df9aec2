#include "suma/mapping/host_store.hpp"

namespace suma::mapping {

void HostSurfelStore::add(const Surfel* surfels, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) groups_[surfels[i].pose_id].push_back(surfels[i]);
  size_ += count;
}

std::size_t HostSurfelStore::reservedBytes() const {
  std::size_t bytes = 0;
  for (const auto& [id, g] : groups_) bytes += g.capacity() * sizeof(Surfel) + sizeof(g) + 4 * sizeof(void*);
  return bytes;
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::take(std::uint32_t pose_id) {
  auto it = groups_.find(pose_id);
  if (it == groups_.end()) return {};
  std::vector<Surfel> out = std::move(it->second);
  groups_.erase(it);
  size_ -= out.size();
  return out;
}

void HostSurfelStore::put(std::uint32_t pose_id, std::vector<Surfel> surfels) {
  take(pose_id);  // drops any group there (take keeps size_ right)
  if (surfels.empty()) return;
  size_ += surfels.size();
  groups_[pose_id] = std::move(surfels);
}

std::vector<HostSurfelStore::Surfel> HostSurfelStore::all() const {
  std::vector<Surfel> out;
  out.reserve(size_);
  for (const auto& [id, g] : groups_) out.insert(out.end(), g.begin(), g.end());
  return out;
}

std::vector<std::uint32_t> farPoseFlags(const std::vector<Eigen::Isometry3d>& poses,
                                        const Eigen::Vector3d& sensor_position, double threshold_m) {
  std::vector<std::uint32_t> far(poses.size());
  const double t2 = threshold_m * threshold_m;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    far[i] = (poses[i].translation() - sensor_position).squaredNorm() > t2 ? 1u : 0u;
  }
  return far;
}

}  // namespace suma::mapping
