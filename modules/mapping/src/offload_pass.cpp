#include <string>
#include <utility>

#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

using shaders::glsl::OffloadParams;
using shaders::glsl::Surfel;

OffloadPass::OffloadPass(const gpu::Context& ctx, std::uint32_t max_blocks)
    : max_blocks_(max_blocks),
      count_(ctx, "mapping/offload_count", 5, sizeof(OffloadParams), gpu::texelBindings(0, 1, 2)),
      scan_(ctx),
      scatter_(ctx, "mapping/offload_scatter", 8, sizeof(OffloadParams), gpu::texelBindings(0, 1, 2, 3)),
      blocks_(ctx, "offload blocks"),
      move_counts_(ctx, (VkDeviceSize(max_blocks) + 1) * 4, gpu::MemoryUsage::DeviceLocal, "offload counts"),
      offsets_(ctx, (VkDeviceSize(max_blocks) + 2) * 4, gpu::MemoryUsage::HostReadback, "offload offsets"),
      far_kept_(ctx, 4, gpu::MemoryUsage::HostReadback, "far surfels kept"),
      moved_(ctx, VkDeviceSize(max_blocks) * SUMA_WG_1D * sizeof(Surfel), gpu::MemoryUsage::HostReadback,
             "offloaded surfels") {}

void OffloadPass::record(gpu::CommandBuffer& cmd, gpu::Buffer& surfels, std::uint32_t count,
                         std::vector<std::uint32_t> blocks, const gpu::Buffer& far_flags,
                         std::uint32_t num_poses, std::uint32_t active_since, gpu::Buffer& block_bounds,
                         gpu::Buffer& block_oldest) {
  if (blocks.size() > max_blocks_) {
    throw Error("OffloadPass: " + std::to_string(blocks.size()) + " blocks listed, at most " +
                std::to_string(max_blocks_));
  }
  groups_ = static_cast<std::uint32_t>(blocks.size());
  cmd.fill(far_kept_, 0u);
  cmd.fill(offsets_, 0u, VkDeviceSize(groups_) * 4, 4);  // the total, when nothing is listed
  if (groups_ == 0) return;
  blocks_.set(std::move(blocks));
  const OffloadParams p{count, groups_, active_since, num_poses};
  cmd.barrier();
  count_.dispatch(cmd, {&surfels, &far_flags, &blocks_.buffer(), &move_counts_, &far_kept_}, p, groups_);
  cmd.barrier();
  scan_.record(cmd, move_counts_, offsets_, count, groups_, 0);
  cmd.barrier();
  scatter_.dispatch(
      cmd,
      {&surfels, &far_flags, &blocks_.buffer(), &offsets_, &moved_, &surfels, &block_bounds, &block_oldest},
      p, groups_);
}

OffloadPass::Counts OffloadPass::counts() const {
  Counts c;
  offsets_.download(&c.moved, 4, VkDeviceSize(groups_) * 4);
  far_kept_.download(&c.far_kept, 4);
  return c;
}

std::vector<Surfel> OffloadPass::moved() const {
  const Counts c = counts();
  std::vector<Surfel> out(c.moved);
  if (c.moved > 0) moved_.download(out.data(), VkDeviceSize(c.moved) * sizeof(Surfel));
  return out;
}

}  // namespace suma::mapping
