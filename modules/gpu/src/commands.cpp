#include "suma/gpu/commands.hpp"

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/context.hpp"
#include "suma/gpu/error.hpp"
#include "vk_init.hpp"

namespace suma::gpu {

CommandBuffer::CommandBuffer(const Context& ctx) : ctx_(&ctx) {
  auto pi = detail::vkInit<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = ctx.queueFamily();
  SUMA_VK(vkCreateCommandPool(ctx.device(), &pi, nullptr, &pool_));
  auto ai = detail::vkInit<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  auto fi = detail::vkInit<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  try {
    SUMA_VK(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_));
    SUMA_VK(vkCreateFence(ctx.device(), &fi, nullptr, &fence_));
  } catch (...) {
    vkDestroyCommandPool(ctx.device(), pool_, nullptr);
    throw;
  }
}

CommandBuffer::~CommandBuffer() {
  if (fence_) vkDestroyFence(ctx_->device(), fence_, nullptr);
  if (pool_) vkDestroyCommandPool(ctx_->device(), pool_, nullptr);
}

void CommandBuffer::begin() {
  SUMA_VK(vkResetCommandBuffer(cmd_, 0));
  auto bi = detail::vkInit<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  SUMA_VK(vkBeginCommandBuffer(cmd_, &bi));
  recording_ = true;
}

void CommandBuffer::end() {
  SUMA_VK(vkEndCommandBuffer(cmd_));
  recording_ = false;
}

void CommandBuffer::submitAndWait() {
  if (recording_) throw VulkanError("submitAndWait: command buffer still recording (call end())");
  auto si = detail::vkInit<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  SUMA_VK(vkResetFences(ctx_->device(), 1, &fence_));
  SUMA_VK(vkQueueSubmit(ctx_->queue(), 1, &si, fence_));
  SUMA_VK(vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX));
}

void CommandBuffer::fill(Buffer& buffer, std::uint32_t value) {
  vkCmdFillBuffer(cmd_, buffer.handle(), 0, VK_WHOLE_SIZE, value);
}

void CommandBuffer::fill(Buffer& buffer, std::uint32_t value, VkDeviceSize offset, VkDeviceSize bytes) {
  if (bytes == 0) return;
  vkCmdFillBuffer(cmd_, buffer.handle(), offset, bytes, value);
}

void CommandBuffer::copy(const Buffer& src, Buffer& dst, VkDeviceSize bytes, VkDeviceSize src_offset,
                         VkDeviceSize dst_offset) {
  VkBufferCopy region{src_offset, dst_offset, bytes};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
}

void CommandBuffer::barrier() {
  auto mb = detail::vkInit<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(
      cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT, 0,
      1, &mb, 0, nullptr, 0, nullptr);
}

}  // namespace suma::gpu
