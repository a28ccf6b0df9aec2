#pragma once
// Paper step 5 on the GPU, one class per compute pass:
//   AssociatePass   measurement <-> surfel of its pixel (compatible: bid; else create / contradict)
//   SurfelUpdatePass the best bid of each surfel updates it
//   SurfelCreatePass new surfels in pixel order (count, group scan, write)
//   MaintainPass    stability penalties and removal
//   CompactPass     reclaims removed surfels' slots, order kept (count, group scan, scatter)
//   OffloadPass     compaction that also moves far, inactive surfels behind the kept ones
//                   (count, two group scans, scatter), for one download to the host
#include <cstdint>
#include <vector>

#include "suma/core/sensor.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/mapping/block_list.hpp"
#include "suma/mapping/map_config.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

/// Buffers the update passes share, sized for one image geometry and map capacity.
struct UpdateBuffers {
  UpdateBuffers(const gpu::Context& ctx, std::size_t pixels, std::uint32_t capacity);
  gpu::Buffer claims;        ///< uint64 per surfel
  gpu::Buffer assoc;         ///< uint per pixel
  gpu::Buffer group_counts;  ///< uint per workgroup
  gpu::Buffer offsets;       ///< uint per workgroup + 1 (last: base + total), host-readable
  gpu::Buffer constants;     ///< MapConstants
  gpu::Buffer first_dead;    ///< uint: lowest slot removed by maintain since it was reset, host-readable
};

using shaders::glsl::UpdateParams;

/// The map update's constants (compatibility, stability, radii) for the shaders, from the config
/// and the sensor's pixel size; the CPU reference uses the same values.
shaders::glsl::MapConstants mapConstants(const MapConfig& config, const SensorGeometry& sensor);

/// Exclusive prefix sum of per-workgroup counts in one workgroup (mapping/scan_groups.comp).
class GroupScan {
 public:
  explicit GroupScan(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& counts, gpu::Buffer& offsets,
              std::uint32_t num_items, std::uint32_t num_groups, std::uint32_t base) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class AssociatePass {
 public:
  explicit AssociatePass(const gpu::Context& ctx);
  /// model_*: the index map (ModelView indices, vertices, normals; rendered points_only, so the
  /// normals' w holds the radius).
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, const gpu::Buffer& model_indices,
              const gpu::Buffer& model_vertices, const gpu::Buffer& model_normals, gpu::Buffer& surfels,
              UpdateBuffers& work) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class SurfelUpdatePass {
 public:
  explicit SurfelUpdatePass(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, gpu::Buffer& surfels, const gpu::Buffer& poses,
              gpu::Buffer& block_bounds, UpdateBuffers& work) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class SurfelCreatePass {
 public:
  explicit SurfelCreatePass(const gpu::Context& ctx);
  /// Writes new surfels from slot p.num_surfels on; afterwards work.offsets[groups] holds the new
  /// count (before clamping to the capacity): read it with newCount().
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, gpu::Buffer& surfels, gpu::Buffer& block_bounds,
              gpu::Buffer& block_oldest, UpdateBuffers& work) const;
  /// Slots in use after the recorded creation (call after the submission completed).
  static std::uint32_t newCount(const UpdateBuffers& work, std::uint32_t pixels);

 private:
  gpu::ComputePipeline count_;
  GroupScan scan_;
  gpu::ComputePipeline write_;
};

class MaintainPass {
 public:
  explicit MaintainPass(const gpu::Context& ctx);
  /// Dispatches only the blocks whose bound (`bounds`: SurfelMap::blockBoundsInUse() before the
  /// update's passes) shows surfels that can change (p.skip_below, p.evict_before).
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, gpu::Buffer& surfels,
              const std::vector<std::uint32_t>& bounds, const UpdateBuffers& work);

 private:
  gpu::ComputePipeline pipeline_;
  BlockList blocks_;
};

class CompactPass {
 public:
  explicit CompactPass(const gpu::Context& ctx);
  /// Copies the live surfels of src[first, count) to dst from slot `first` on, in order (dst's
  /// slots below `first` are not written: the caller keeps them); the new count (first + live) is
  /// compactedCount() after the submission. Rebuilds `block_bounds` and `block_oldest` (SurfelMap)
  /// from block first / SUMA_WG_1D on, for dst; `first` must be a multiple of SUMA_WG_1D (throws
  /// suma::Error otherwise).
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& src, std::uint32_t count, gpu::Buffer& dst,
              gpu::Buffer& block_bounds, gpu::Buffer& block_oldest, UpdateBuffers& work,
              std::uint32_t first = 0) const;
  static std::uint32_t compactedCount(const UpdateBuffers& work, std::uint32_t count,
                                      std::uint32_t first = 0);

 private:
  gpu::ComputePipeline count_;
  GroupScan scan_;
  gpu::ComputePipeline scatter_;
};

/// The active-area offload, in place (paper step 5, bounded memory; docs/decisions.md 112): of the
/// listed blocks of `surfels` (slots [0, count) in use), the live surfels that are inactive
/// (updated < active_since) and whose creating pose is flagged in `far_flags` (uint per pose id,
/// != 0: far) are copied in slot order to a host-readable range and removed from their slots (flags
/// cleared, as maintain removes; compaction reclaims the slots). The other surfels stay where they
/// are, and the listed blocks' bounds are rebuilt from them. At most max_blocks blocks per record
/// (throws suma::Error beyond). After the submission: counts() and moved().
class OffloadPass {
 public:
  OffloadPass(const gpu::Context& ctx, std::uint32_t max_blocks);
  void record(gpu::CommandBuffer& cmd, gpu::Buffer& surfels, std::uint32_t count,
              std::vector<std::uint32_t> blocks, const gpu::Buffer& far_flags, std::uint32_t num_poses,
              std::uint32_t active_since, gpu::Buffer& block_bounds, gpu::Buffer& block_oldest);
  struct Counts {
    std::uint32_t moved = 0;
    std::uint32_t far_kept = 0;  ///< live surfels of far poses that stayed (active ones), listed blocks
  };
  Counts counts() const;
  /// The surfels the recorded offload moved, in slot order (call after the submission).
  std::vector<shaders::glsl::Surfel> moved() const;
  std::uint32_t maxBlocks() const { return max_blocks_; }

 private:
  std::uint32_t max_blocks_;
  std::uint32_t groups_ = 0;  ///< blocks of the last record
  gpu::ComputePipeline count_;
  GroupScan scan_;
  gpu::ComputePipeline scatter_;
  BlockList blocks_;
  gpu::Buffer move_counts_;  ///< uint per listed block: surfels moved
  gpu::Buffer offsets_;      ///< uint per listed block + 1 (last: the total), host-readable
  gpu::Buffer far_kept_;     ///< uint, host-readable
  gpu::Buffer moved_;        ///< Surfel per listed slot at most, host-readable
};

}  // namespace suma::mapping
