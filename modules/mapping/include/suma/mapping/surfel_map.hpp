#pragma once
// The surfel map on the GPU: surfels in the frame of the scan that created them, and the pose of
// every scan. A pose-graph correction rewrites poses only; the surfels follow.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "suma/gpu/buffer.hpp"
#include "suma/mapping/host_store.hpp"
#include "suma/mapping/map_config.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

using GpuSurfel = shaders::glsl::Surfel;

class SurfelMap {
 public:
  SurfelMap(const gpu::Context& ctx, const MapConfig& config);

  const MapConfig& config() const { return config_; }
  std::uint32_t size() const { return count_; }        ///< slots in use (live or awaiting compaction)
  std::uint32_t gpuSurfels() const { return count_; }  ///< = size(): slots in use on the GPU
  /// Surfels held in host memory (outside the active area, MapConfig::active_area_radius_m).
  std::size_t offloaded() const { return host_.size(); }
  std::size_t offloadedBytes() const { return host_.bytes(); }          ///< their payload, 48 bytes each
  std::size_t hostStoreBytes() const { return host_.reservedBytes(); }  ///< host memory the store holds
  const HostSurfelStore& hostStore() const { return host_; }
  HostSurfelStore& hostStore() { return host_; }
  std::uint32_t capacity() const { return config_.capacity; }

  /// Sets the pose of scan `id` (T_world_scan); the poses grow with the scans.
  void setPose(std::uint32_t id, const Eigen::Isometry3d& T_world_scan);
  const Eigen::Isometry3d& pose(std::uint32_t id) const { return poses_.at(id); }
  const std::vector<Eigen::Isometry3d>& poses() const { return poses_; }
  std::uint32_t numPoses() const { return static_cast<std::uint32_t>(poses_.size()); }
  /// Counts the changes of a pose other than the newest (a correction): what a view rendered from
  /// the poses can tell its staleness by.
  std::uint64_t poseRevision() const { return pose_revision_; }

  gpu::Buffer& surfels() { return *surfels_[current_]; }
  const gpu::Buffer& surfels() const { return *surfels_[current_]; }
  gpu::Buffer& spareSurfels() { return *surfels_[1 - current_]; }
  /// Per block of SUMA_WG_1D slots, an upper bound of `updated` over its live surfels
  /// (SUMA_BLOCK_UNKNOWN: none known). Active renders and maintain skip blocks that it shows
  /// cannot be drawn or change; every pass that writes surfels keeps it a bound (docs/decisions.md 33).
  gpu::Buffer& blockBounds() { return *block_bounds_; }
  const gpu::Buffer& blockBounds() const { return *block_bounds_; }
  /// Per block, a lower bound of `created` over its live surfels (SUMA_BLOCK_EMPTY: none written
  /// since the last rebuild, 0: unknown): with blockBounds() it bounds the lifetimes [created,
  /// updated] of a block, which the loop closer's windowed old view culls by (docs/decisions.md 96).
  gpu::Buffer& blockOldest() { return *block_oldest_; }
  const gpu::Buffer& blockOldest() const { return *block_oldest_; }
  std::uint32_t numBlocks() const { return config_.capacity / SUMA_WG_1D + 1; }
  /// The bounds of the blocks in use (a copy where the buffer is mapped, as on lavapipe; else a
  /// download): what the passes choose their blocks from (BlockList).
  std::vector<std::uint32_t> blockBoundsInUse() const;
  std::vector<std::uint32_t> blockOldestInUse() const;
  /// Every block unknown (never skipped), both bounds: after writing surfels to the GPU directly.
  void invalidateBlockBounds();
  /// Uploads `surfels` behind the slots in use, bounds their blocks and counts them (throws
  /// suma::Error beyond the capacity). Uploads by hand through surfels() must invalidateBlockBounds().
  void append(const std::vector<GpuSurfel>& surfels);

  /// Visits all live surfels in runs, the GPU's (in slot order, downloaded a chunk at a time) then
  /// the host-held ones (by pose id, spilled groups read back one at a time): export without a
  /// copy of the whole map. Positions stay in their scan frames.
  void forEachLive(const std::function<void(const GpuSurfel*, std::size_t)>& visit) const;
  void forEachLiveOnGpu(const std::function<void(const GpuSurfel*, std::size_t)>& visit) const;
  /// Live surfels on the GPU (one pass over the slots); offloaded() counts the host-held ones.
  std::size_t liveOnGpu() const;
  /// Host copy of all live surfels in forEachLive order (tests, small maps).
  std::vector<GpuSurfel> download() const;
  /// The live surfels on the GPU only, in slot order.
  std::vector<GpuSurfel> downloadGpu() const;
  /// The centres, in the map frame at the current poses, of the live surfels created at scan
  /// `first_scan` or later, among the last `tail_slots` slots in use: a viewer's stream of what the
  /// map gained (new surfels are appended behind the slots in use, and compaction keeps their
  /// order; surfels returned from the host are older and filtered out). One download of at most
  /// tail_slots x 48 bytes (a copy where the buffer is mapped, as on lavapipe).
  std::vector<Eigen::Vector3f> createdSince(std::uint32_t first_scan, std::uint32_t tail_slots) const;

 private:
  // The count of slots in use and the double buffer follow what the GPU passes wrote, which only
  // the code that records them and reads their counts back knows: MapUpdater (compaction, offload,
  // creation). Nothing else moves them; tests of single passes use SurfelMapTestAccess.
  friend class MapUpdater;
  friend struct SurfelMapTestAccess;
  /// After `appended` were uploaded at slots [first, first + appended.size()): bounds their blocks
  /// (the first one, shared with older surfels, becomes unknown).
  void boundAppended(std::uint32_t first, const std::vector<GpuSurfel>& appended);
  /// After compaction into spareSurfels(): swap roles and set the new count.
  void swapAfterCompaction(std::uint32_t count);
  /// After the create pass appended surfels (count read back from the GPU).
  void setSize(std::uint32_t count) { count_ = count; }

  MapConfig config_;
  std::unique_ptr<gpu::Buffer> surfels_[2];
  int current_ = 0;
  std::uint32_t count_ = 0;
  std::vector<Eigen::Isometry3d> poses_;
  std::uint64_t pose_revision_ = 0;
  std::unique_ptr<gpu::Buffer> block_bounds_;
  std::unique_ptr<gpu::Buffer> block_oldest_;
  HostSurfelStore host_;
};

}  // namespace suma::mapping
