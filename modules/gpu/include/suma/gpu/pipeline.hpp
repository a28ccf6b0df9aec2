#pragma once
// A compute pipeline built from embedded SPIR-V: N buffers at bindings 0..N-1 (push descriptors),
// each a storage buffer or, for read-only inputs, a uniform texel buffer; one push-constant block.
#include <cstdint>
#include <initializer_list>
#include <string>

#include <vulkan/vulkan.h>

namespace suma::gpu {

class Buffer;
class CommandBuffer;
class Context;

/// The texel_bindings mask that makes the listed bindings uniform texel buffers.
template <typename... Binding>
constexpr std::uint32_t texelBindings(Binding... binding) {
  return ((1u << static_cast<std::uint32_t>(binding)) | ... | 0u);
}

class ComputePipeline {
 public:
  /// Bit i of texel_bindings makes binding i a uniform texel buffer (the buffer's texelView(),
  /// read in the shader as a usamplerBuffer) instead of a storage buffer.
  ComputePipeline(const Context& ctx, const std::string& shader, std::uint32_t num_buffers,
                  std::uint32_t push_constant_bytes, std::uint32_t texel_bindings = 0);
  ~ComputePipeline();
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  const std::string& shader() const { return shader_; }

  /// Records bind + push descriptors + push constants + dispatch of (gx, gy, gz) workgroups.
  void dispatch(CommandBuffer& cmd, std::initializer_list<const Buffer*> buffers, const void* push,
                std::uint32_t gx, std::uint32_t gy = 1, std::uint32_t gz = 1) const;

  template <typename Push>
  void dispatch(CommandBuffer& cmd, std::initializer_list<const Buffer*> buffers, const Push& push,
                std::uint32_t gx, std::uint32_t gy = 1, std::uint32_t gz = 1) const {
    checkPushSize(sizeof(Push));
    dispatch(cmd, buffers, static_cast<const void*>(&push), gx, gy, gz);
  }

  /// Number of workgroups of size `group` that cover `n` items.
  static std::uint32_t groups(std::uint64_t n, std::uint32_t group);

 private:
  void checkPushSize(std::size_t bytes) const;
  bool isTexel(std::uint32_t binding) const { return (texel_bindings_ >> binding) & 1u; }
  void release();

  const Context* ctx_;
  std::string shader_;
  std::uint32_t num_buffers_;
  std::uint32_t push_bytes_;
  std::uint32_t texel_bindings_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace suma::gpu
