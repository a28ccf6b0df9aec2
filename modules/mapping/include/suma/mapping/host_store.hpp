#pragma once
// Host memory of the surfel map: surfels that left the active area, grouped by the scan that created
// them (pose_id), each group in its GPU order. Surfels stay in their creating frame, so a pose
// correction moves them too, with no rewrite. Iteration is by ascending pose_id: deterministic.
//
// Bounded: beyond a memory budget the oldest groups (lowest pose id) are written to a spill file
// (an unnamed file in TMPDIR, gone when the process ends) and read back when they return to the
// GPU or the map is exported, so that memory stays flat on long drives (docs/decisions.md 37).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

class HostSurfelStore {
 public:
  using Surfel = shaders::glsl::Surfel;

  /// memory_budget_bytes: surfel payload kept in memory before groups spill to disk; 0: no limit.
  explicit HostSurfelStore(std::size_t memory_budget_bytes = 0);
  ~HostSurfelStore();
  HostSurfelStore(HostSurfelStore&&) noexcept;
  HostSurfelStore& operator=(HostSurfelStore&&) noexcept;
  HostSurfelStore(const HostSurfelStore&) = delete;
  HostSurfelStore& operator=(const HostSurfelStore&) = delete;

  /// Appends surfels (any pose ids) to their pose's group, keeping their order.
  void add(const Surfel* surfels, std::size_t count);
  void add(const std::vector<Surfel>& surfels) { add(surfels.data(), surfels.size()); }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Surfel payload held, in memory and spilled (size() x 48 bytes).
  std::size_t bytes() const { return size_ * sizeof(Surfel); }
  /// Payload in memory, and in the spill file.
  std::size_t memoryBytes() const { return memory_size_ * sizeof(Surfel); }
  std::size_t spilledBytes() const { return (size_ - memory_size_) * sizeof(Surfel); }
  /// Bytes the spill file has grown to. The space of groups read back is reused, a group split
  /// over several free ranges where no one range holds it, and the file only grows when no free
  /// byte is left: it is never larger than the most ever spilled at once (spilledPeakBytes()).
  std::size_t spillFileBytes() const { return static_cast<std::size_t>(file_end_); }
  /// The most payload ever in the spill file at once (any moment, not only between calls).
  std::size_t spilledPeakBytes() const { return spilled_peak_; }
  /// Bytes of the spill file that are free for reuse.
  std::size_t spillFileFreeBytes() const;
  std::size_t memoryBudgetBytes() const { return budget_; }
  /// Host memory held, including the groups' spare vector capacity.
  std::size_t reservedBytes() const;

  /// Pose ids of every group (in memory or spilled), ascending.
  std::vector<std::uint32_t> poseIds() const;
  /// Surfels in the group of `pose_id` (0 if none).
  std::size_t groupSize(std::uint32_t pose_id) const;
  /// A copy of the group of `pose_id` (empty if none), read back if spilled.
  std::vector<Surfel> group(std::uint32_t pose_id) const;
  /// Removes and returns the group of `pose_id` (empty if none), reading it back if spilled.
  std::vector<Surfel> take(std::uint32_t pose_id);
  /// Puts a group back (replacing it; used for the part of a group that did not return).
  void put(std::uint32_t pose_id, std::vector<Surfel> surfels);

  /// Calls visit(pose_id, surfels, count) for every group, by ascending pose id; spilled groups
  /// are read into a scratch buffer (no copy of the whole store).
  void forEach(const std::function<void(std::uint32_t, const Surfel*, std::size_t)>& visit) const;
  /// All host-held surfels, by ascending pose id, each group in order (tests; export uses forEach).
  std::vector<Surfel> all() const;

 private:
  /// A byte range of the spill file.
  struct Piece {
    std::int64_t offset;
    std::int64_t bytes;
  };
  /// Where a spilled group lies: its surfels, in order, over one or more pieces of the file.
  struct Extent {
    std::vector<Piece> pieces;
    std::size_t count = 0;
  };
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  void spillOverBudget();
  std::vector<Surfel> readBack(const Extent& e) const;
  /// Where a group of `bytes` goes in the spill file: the smallest free range that holds it; where
  /// none does, every free range (largest first) and then the end of the file. So the file grows
  /// only once the free list is empty, and then to exactly the payload spilled.
  std::vector<Piece> allocate(std::int64_t bytes);
  /// Returns a spilled group's pieces to the free list (merged with free neighbours).
  void release(const Extent& e);
  /// Reads a spilled group back, frees its range and forgets it (the memory/size counts are the
  /// caller's).
  std::vector<Surfel> unspill(std::map<std::uint32_t, Extent>::iterator s);

  std::map<std::uint32_t, std::vector<Surfel>> memory_;
  std::map<std::uint32_t, Extent> spilled_;
  std::size_t size_ = 0;
  std::size_t memory_size_ = 0;
  std::size_t budget_ = 0;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::string spill_dir_;  ///< where the spill file was made (TMPDIR), for error messages
  std::int64_t file_end_ = 0;
  std::size_t spilled_peak_ = 0;
  std::map<std::int64_t, std::int64_t> free_;  // offset -> bytes, disjoint, never adjacent
};

/// Per pose id: 1 where the pose's position lies farther than `threshold_m` (3D distance) from
/// `sensor_position`, else 0 (the far flags the offload passes read).
std::vector<std::uint32_t> farPoseFlags(const std::vector<Eigen::Isometry3d>& poses,
                                        const Eigen::Vector3d& sensor_position, double threshold_m);

/// Whether the pose lies within `radius_m` (3D) of `sensor_position` (the return test).
inline bool withinRadius(const Eigen::Isometry3d& pose, const Eigen::Vector3d& sensor_position,
                         double radius_m) {
  return (pose.translation() - sensor_position).squaredNorm() <= radius_m * radius_m;
}

}  // namespace suma::mapping
