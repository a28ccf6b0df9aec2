#include <string>

#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

using shaders::glsl::ScanParams;

CompactPass::CompactPass(const gpu::Context& ctx)
    : count_(ctx, "mapping/compact_count", 2, sizeof(ScanParams), gpu::texelBindings(0)),
      scan_(ctx),
      scatter_(ctx, "mapping/compact_scatter", 5, sizeof(ScanParams), gpu::texelBindings(0, 1)) {}

void CompactPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& src, std::uint32_t count,
                         gpu::Buffer& dst, gpu::Buffer& block_bounds, gpu::Buffer& block_oldest,
                         UpdateBuffers& work, std::uint32_t first) const {
  if (first % SUMA_WG_1D != 0 || first > count) {
    throw Error("CompactPass: first slot " + std::to_string(first) + " is not a block start within " +
                std::to_string(count) + " slots");
  }
  const std::uint32_t items = count - first;
  const std::uint32_t groups = gpu::ComputePipeline::groups(items, SUMA_WG_1D);
  const ScanParams p{items, groups, first, first};
  // The scatter raises each block from `first` on to its surfels' latest update and lowers it to
  // their oldest creation; blocks below keep theirs.
  const VkDeviceSize first_block = VkDeviceSize(first / SUMA_WG_1D) * 4;
  cmd.fill(block_bounds, 0u, first_block, block_bounds.size() - first_block);
  cmd.fill(block_oldest, SUMA_BLOCK_EMPTY, first_block, block_oldest.size() - first_block);
  if (groups == 0) {
    cmd.fill(work.offsets, first, 0, 4);
    return;
  }
  count_.dispatch(cmd, {&src, &work.group_counts}, p, groups);
  cmd.barrier();
  scan_.record(cmd, work.group_counts, work.offsets, items, groups, first);
  cmd.barrier();
  scatter_.dispatch(cmd, {&src, &work.offsets, &dst, &block_bounds, &block_oldest}, p, groups);
}

std::uint32_t CompactPass::compactedCount(const UpdateBuffers& work, std::uint32_t count,
                                          std::uint32_t first) {
  std::uint32_t total = 0;
  work.offsets.download(&total, 4, VkDeviceSize(gpu::ComputePipeline::groups(count - first, SUMA_WG_1D)) * 4);
  return total;
}

}  // namespace suma::mapping
