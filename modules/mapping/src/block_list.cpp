#include "suma/mapping/block_list.hpp"

#include <algorithm>
#include <utility>

#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

BlockList::BlockList(const gpu::Context& ctx, std::string name)
    : ctx_(&ctx),
      name_(std::move(name)),
      buffer_(std::make_unique<gpu::Buffer>(ctx, 4096 * 4, gpu::MemoryUsage::HostUpload, name_)) {}

void BlockList::set(std::vector<std::uint32_t> blocks) {
  const VkDeviceSize bytes = std::max<VkDeviceSize>(4, VkDeviceSize(blocks.size()) * 4);
  if (buffer_->size() < bytes) {
    VkDeviceSize capacity = buffer_->size();
    while (capacity < bytes) capacity *= 2;
    buffer_ = std::make_unique<gpu::Buffer>(*ctx_, capacity, gpu::MemoryUsage::HostUpload, name_);
  }
  if (!blocks.empty()) buffer_->upload(blocks.data(), VkDeviceSize(blocks.size()) * 4);
  blocks_ = std::move(blocks);
}

std::uint32_t BlockList::slots(std::uint32_t slots_in_use) const {
  std::uint32_t slots = 0;
  for (const std::uint32_t b : blocks_) {
    const std::uint32_t first = b * SUMA_WG_1D;
    if (first < slots_in_use) slots += std::min<std::uint32_t>(SUMA_WG_1D, slots_in_use - first);
  }
  return slots;
}

}  // namespace suma::mapping
