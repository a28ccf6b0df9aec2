#pragma once
// Paper step 5 on the GPU, one class per compute pass:
//   AssociatePass   measurement <-> surfel of its pixel (compatible: bid; else create / contradict)
//   SurfelUpdatePass the best bid of each surfel updates it
//   SurfelCreatePass new surfels in pixel order (count, group scan, write)
//   MaintainPass    stability penalties and removal
//   CompactPass     reclaims removed surfels' slots, order kept (count, group scan, scatter)
#include <cstdint>

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::gpu {
class CommandBuffer;
}

namespace suma::mapping {

/// Buffers the update passes share, sized for one image geometry and map capacity.
struct UpdateBuffers {
  UpdateBuffers(const gpu::Context& ctx, std::size_t pixels, std::uint32_t capacity);
  gpu::Buffer claims;        ///< uint64 per surfel
  gpu::Buffer assoc;         ///< uint per pixel
  gpu::Buffer group_counts;  ///< uint per workgroup
  gpu::Buffer offsets;       ///< uint per workgroup + 1 (last: base + total), host-readable
  gpu::Buffer constants;     ///< MapConstants
};

using shaders::glsl::UpdateParams;

/// Exclusive prefix sum of per-workgroup counts in one workgroup (mapping/scan_groups.comp).
class GroupScan {
 public:
  explicit GroupScan(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& counts, gpu::Buffer& offsets, std::uint32_t num_items,
              std::uint32_t num_groups, std::uint32_t base) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class AssociatePass {
 public:
  explicit AssociatePass(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, const gpu::Buffer& model_indices, gpu::Buffer& surfels,
              const gpu::Buffer& poses, UpdateBuffers& work) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class SurfelUpdatePass {
 public:
  explicit SurfelUpdatePass(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, gpu::Buffer& surfels, const gpu::Buffer& poses,
              UpdateBuffers& work) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class SurfelCreatePass {
 public:
  explicit SurfelCreatePass(const gpu::Context& ctx);
  /// Writes new surfels from slot p.num_surfels on; afterwards work.offsets[groups] holds the new
  /// count (before clamping to the capacity): read it with newCount().
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
              const gpu::Buffer& data_normals, gpu::Buffer& surfels, UpdateBuffers& work) const;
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
  void record(gpu::CommandBuffer& cmd, const UpdateParams& p, gpu::Buffer& surfels, const UpdateBuffers& work) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class CompactPass {
 public:
  explicit CompactPass(const gpu::Context& ctx);
  /// Copies the live surfels of src[0, count) to dst in order; the new count is
  /// work.offsets[groups(count)] after the submission (compactedCount()).
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& src, std::uint32_t count, gpu::Buffer& dst,
              UpdateBuffers& work) const;
  static std::uint32_t compactedCount(const UpdateBuffers& work, std::uint32_t count);

 private:
  gpu::ComputePipeline count_;
  GroupScan scan_;
  gpu::ComputePipeline scatter_;
};

}  // namespace suma::mapping
