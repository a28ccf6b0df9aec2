#include "suma/mapping/block_list.hpp"

#include <algorithm>
#include <utility>

namespace suma::mapping {

BlockList::BlockList(const gpu::Context& ctx, std::string name)
    : ctx_(&ctx),
      name_(std::move(name)),
      buffer_(std::make_unique<gpu::Buffer>(ctx, 4096 * 4, gpu::MemoryUsage::HostUpload, name_)) {}

void BlockList::set(const std::vector<std::uint32_t>& blocks) {
  const VkDeviceSize bytes = std::max<VkDeviceSize>(4, VkDeviceSize(blocks.size()) * 4);
  if (buffer_->size() < bytes) {
    VkDeviceSize capacity = buffer_->size();
    while (capacity < bytes) capacity *= 2;
    buffer_ = std::make_unique<gpu::Buffer>(*ctx_, capacity, gpu::MemoryUsage::HostUpload, name_);
  }
  if (!blocks.empty()) buffer_->upload(blocks.data(), VkDeviceSize(blocks.size()) * 4);
  size_ = static_cast<std::uint32_t>(blocks.size());
}

}  // namespace suma::mapping
