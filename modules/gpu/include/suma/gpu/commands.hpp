#pragma once
// Command recording for compute work: one pool, one primary command buffer, one fence.
#include <cstdint>

#include <vulkan/vulkan.h>

namespace suma::gpu {

class Buffer;
class Context;

class CommandBuffer {
 public:
  explicit CommandBuffer(const Context& ctx);
  ~CommandBuffer();
  CommandBuffer(const CommandBuffer&) = delete;
  CommandBuffer& operator=(const CommandBuffer&) = delete;

  VkCommandBuffer handle() const { return cmd_; }
  const Context& context() const { return *ctx_; }

  /// Starts a new recording (the previous submission must have completed).
  void begin();
  void end();
  /// Submits and blocks until the GPU is done.
  void submitAndWait();

  /// vkCmdFillBuffer over the whole buffer with a 32-bit pattern.
  void fill(Buffer& buffer, std::uint32_t value);
  /// vkCmdFillBuffer over [offset, offset + bytes) (both multiples of 4; bytes 0 records nothing).
  void fill(Buffer& buffer, std::uint32_t value, VkDeviceSize offset, VkDeviceSize bytes);
  void copy(const Buffer& src, Buffer& dst, VkDeviceSize bytes, VkDeviceSize src_offset = 0,
            VkDeviceSize dst_offset = 0);
  /// Makes all earlier compute and transfer writes visible to later compute, transfer and host access.
  void barrier();

 private:
  const Context* ctx_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  bool recording_ = false;
};

}  // namespace suma::gpu
