#include "suma/gpu/pipeline.hpp"

#include <vector>

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/context.hpp"
#include "suma/gpu/error.hpp"
#include "suma/shaders/registry.hpp"
#include "vk_init.hpp"

namespace suma::gpu {

ComputePipeline::ComputePipeline(const Context& ctx, const std::string& shader, std::uint32_t num_buffers,
                                 std::uint32_t push_constant_bytes, std::uint32_t texel_bindings)
    : ctx_(&ctx),
      shader_(shader),
      num_buffers_(num_buffers),
      push_bytes_(push_constant_bytes),
      texel_bindings_(texel_bindings) {
  if (push_constant_bytes > ctx.limits().maxPushConstantsSize) {
    throw VulkanError("shader '" + shader + "': " + std::to_string(push_constant_bytes) +
                      " bytes of push constants exceed the device limit of " +
                      std::to_string(ctx.limits().maxPushConstantsSize));
  }
  const shaders::SpirvView code = shaders::spirv(shader);
  try {
    auto mi = detail::vkInit<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    mi.codeSize = code.count * sizeof(std::uint32_t);
    mi.pCode = code.words;
    SUMA_VK(vkCreateShaderModule(ctx.device(), &mi, nullptr, &module_));

    std::vector<VkDescriptorSetLayoutBinding> bindings(num_buffers);
    for (std::uint32_t i = 0; i < num_buffers; ++i) {
      bindings[i] = {i,
                     isTexel(i) ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                     1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    }
    auto li =
        detail::vkInit<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    li.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
    li.bindingCount = num_buffers;
    li.pBindings = bindings.data();
    SUMA_VK(vkCreateDescriptorSetLayout(ctx.device(), &li, nullptr, &set_layout_));

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
    auto pli = detail::vkInit<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &set_layout_;
    pli.pushConstantRangeCount = push_constant_bytes > 0 ? 1 : 0;
    pli.pPushConstantRanges = &range;
    SUMA_VK(vkCreatePipelineLayout(ctx.device(), &pli, nullptr, &layout_));

    auto ci = detail::vkInit<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    ci.stage =
        detail::vkInit<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module_;
    ci.stage.pName = "main";
    ci.layout = layout_;
    SUMA_VK(vkCreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_));
    ctx.setName(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<std::uint64_t>(pipeline_), shader.c_str());
  } catch (...) {
    release();
    throw;
  }
}

ComputePipeline::~ComputePipeline() { release(); }

void ComputePipeline::release() {
  VkDevice d = ctx_->device();
  if (pipeline_) vkDestroyPipeline(d, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(d, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(d, set_layout_, nullptr);
  if (module_) vkDestroyShaderModule(d, module_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
  module_ = VK_NULL_HANDLE;
}

void ComputePipeline::checkPushSize(std::size_t bytes) const {
  if (bytes != push_bytes_) {
    throw VulkanError("shader '" + shader_ + "': push constants of " + std::to_string(bytes) +
                      " bytes given, pipeline declares " + std::to_string(push_bytes_));
  }
}

void ComputePipeline::dispatch(CommandBuffer& cmd, std::initializer_list<const Buffer*> buffers,
                               const void* push, std::uint32_t gx, std::uint32_t gy, std::uint32_t gz) const {
  if (buffers.size() != num_buffers_) {
    throw VulkanError("shader '" + shader_ + "': " + std::to_string(buffers.size()) +
                      " buffers given, pipeline declares " + std::to_string(num_buffers_));
  }
  std::vector<VkDescriptorBufferInfo> infos;
  infos.reserve(num_buffers_);
  const VkDeviceSize max_range = ctx_->limits().maxStorageBufferRange;
  std::vector<VkBufferView> views(num_buffers_, VK_NULL_HANDLE);
  std::uint32_t index = 0;
  for (const Buffer* b : buffers) {
    const std::uint32_t binding = index++;
    if (isTexel(binding)) {
      if (!b->texelView() || b->texelBytes() < b->size()) {
        throw VulkanError("buffer '" + b->name() + "' (" + std::to_string(b->size()) +
                          " bytes) has no texel view covering it (maxTexelBufferElements) for shader '" +
                          shader_ + "'");
      }
      views[binding] = b->texelView();
    }
    if (b->size() > max_range) {
      throw VulkanError("buffer '" + b->name() + "' (" + std::to_string(b->size()) +
                        " bytes) exceeds maxStorageBufferRange (" + std::to_string(max_range) + ")");
    }
    infos.push_back({b->handle(), 0, VK_WHOLE_SIZE});
  }
  std::vector<VkWriteDescriptorSet> writes(num_buffers_);
  for (std::uint32_t i = 0; i < num_buffers_; ++i) {
    writes[i] = detail::vkInit<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    if (isTexel(i)) {
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      writes[i].pTexelBufferView = &views[i];
    } else {
      writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[i].pBufferInfo = &infos[i];
    }
  }
  vkCmdBindPipeline(cmd.handle(), VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  ctx_->cmdPushDescriptorSet(cmd.handle(), VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, num_buffers_,
                             writes.data());
  if (push_bytes_ > 0) {
    vkCmdPushConstants(cmd.handle(), layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes_, push);
  }
  if (gx > 0 && gy > 0 && gz > 0) vkCmdDispatch(cmd.handle(), gx, gy, gz);
}

std::uint32_t ComputePipeline::groups(std::uint64_t n, std::uint32_t group) {
  return static_cast<std::uint32_t>((n + group - 1) / group);
}

}  // namespace suma::gpu
