#include "suma/gpu/commands.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

using shaders::glsl::OffloadParams;

OffloadPass::OffloadPass(const gpu::Context& ctx, std::uint32_t capacity)
    : count_(ctx, "mapping/offload_count", 5, sizeof(OffloadParams), gpu::texelBindings(0, 1)),
      scan_(ctx),
      scatter_(ctx, "mapping/offload_scatter", 7, sizeof(OffloadParams), gpu::texelBindings(0, 1, 2, 3)),
      far_counts_(ctx, (VkDeviceSize(capacity) / SUMA_WG_1D + 2) * 4, gpu::MemoryUsage::DeviceLocal,
                  "offload counts"),
      far_offsets_(ctx, (VkDeviceSize(capacity) / SUMA_WG_1D + 2) * 4, gpu::MemoryUsage::HostReadback,
                   "offload offsets"),
      far_kept_(ctx, 4, gpu::MemoryUsage::HostReadback, "far surfels kept") {}

void OffloadPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& src, std::uint32_t count,
                         const gpu::Buffer& far_flags, std::uint32_t num_poses, std::uint32_t active_since,
                         gpu::Buffer& dst, gpu::Buffer& block_bounds, gpu::Buffer& block_oldest,
                         UpdateBuffers& work) const {
  const std::uint32_t groups = gpu::ComputePipeline::groups(count, SUMA_WG_1D);
  // The scatter raises each kept block to its surfels' latest update, lowers it to their oldest creation.
  cmd.fill(block_bounds, 0u);
  cmd.fill(block_oldest, SUMA_BLOCK_EMPTY);
  if (groups == 0) {
    cmd.fill(work.offsets, 0u, 0, 4);
    cmd.fill(far_offsets_, 0u, 0, 4);
    cmd.fill(far_kept_, 0u);
    return;
  }
  const OffloadParams p{count, groups, active_since, num_poses};
  cmd.fill(far_kept_, 0u);
  cmd.barrier();
  count_.dispatch(cmd, {&src, &far_flags, &work.group_counts, &far_counts_, &far_kept_}, p, groups);
  cmd.barrier();
  scan_.record(cmd, work.group_counts, work.offsets, count, groups, 0);
  scan_.record(cmd, far_counts_, far_offsets_, count, groups, 0);
  cmd.barrier();
  scatter_.dispatch(cmd, {&src, &far_flags, &work.offsets, &far_offsets_, &dst, &block_bounds, &block_oldest},
                    p, groups);
}

OffloadPass::Counts OffloadPass::counts(const UpdateBuffers& work, std::uint32_t count) const {
  const VkDeviceSize at = VkDeviceSize(gpu::ComputePipeline::groups(count, SUMA_WG_1D)) * 4;
  Counts c;
  work.offsets.download(&c.kept, 4, at);
  far_offsets_.download(&c.moved, 4, at);
  far_kept_.download(&c.far_kept, 4);
  return c;
}

}  // namespace suma::mapping
