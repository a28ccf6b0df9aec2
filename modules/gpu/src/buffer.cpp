#include "suma/gpu/buffer.hpp"

#include <algorithm>
#include <cstring>

#include "suma/gpu/commands.hpp"
#include "suma/gpu/context.hpp"
#include "suma/gpu/error.hpp"
#include "vk_init.hpp"

namespace suma::gpu {

namespace {

constexpr VkMemoryPropertyFlags kHostCoherent =
    VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

// First memory type allowed by `bits` that has all of `required`, preferring those with `preferred`.
int findMemoryType(const VkPhysicalDeviceMemoryProperties& mem, std::uint32_t bits,
                   VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  int fallback = -1;
  for (std::uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
    if (!(bits & (1u << i))) continue;
    const VkMemoryPropertyFlags f = mem.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return static_cast<int>(i);
    if (fallback < 0) fallback = static_cast<int>(i);
  }
  return fallback;
}

}  // namespace

Buffer::Buffer(const Context& ctx, VkDeviceSize bytes, MemoryUsage usage, const std::string& name,
               TexelView texel_view)
    : ctx_(&ctx), size_(bytes), name_(name) {
  if (bytes == 0) throw VulkanError("buffer '" + name + "': size must be > 0");
  auto bi = detail::vkInit<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  const bool with_view = texel_view == TexelView::Create;
  bi.size = with_view ? (bytes + 15) / 16 * 16 : bytes;  // whole texels: the view covers every byte
  bi.usage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
      VK_BUFFER_USAGE_TRANSFER_DST_BIT |
      (with_view ? VkBufferUsageFlags{VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT} : VkBufferUsageFlags{0});
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  SUMA_VK(vkCreateBuffer(ctx.device(), &bi, nullptr, &buffer_));
  try {
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
    int type = -1;
    switch (usage) {
      case MemoryUsage::DeviceLocal:
        type = findMemoryType(ctx.memoryProperties(), req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                              0);
        if (type < 0) type = findMemoryType(ctx.memoryProperties(), req.memoryTypeBits, 0, 0);
        break;
      case MemoryUsage::HostUpload:
        type = findMemoryType(ctx.memoryProperties(), req.memoryTypeBits, kHostCoherent, 0);
        break;
      case MemoryUsage::HostReadback:
        type = findMemoryType(ctx.memoryProperties(), req.memoryTypeBits, kHostCoherent,
                              VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        break;
    }
    if (type < 0) throw VulkanError("buffer '" + name + "': no suitable memory type");
    auto ai = detail::vkInit<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = static_cast<std::uint32_t>(type);
    const VkResult r = vkAllocateMemory(ctx.device(), &ai, nullptr, &memory_);
    if (r != VK_SUCCESS) {
      throw VulkanError("vkAllocateMemory for buffer '" + name + "' (" + std::to_string(bytes) +
                            " bytes) failed: " + resultName(r),
                        r);
    }
    SUMA_VK(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0));
    const VkMemoryPropertyFlags flags = ctx.memoryProperties().memoryTypes[type].propertyFlags;
    if ((flags & kHostCoherent) == kHostCoherent) {
      SUMA_VK(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
    }
    ctx.setName(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<std::uint64_t>(buffer_), name.c_str());
    if (with_view) {
      const VkDeviceSize max_texel_bytes = VkDeviceSize(ctx.limits().maxTexelBufferElements) * 16;
      texel_bytes_ = std::min(bi.size, max_texel_bytes);
      auto vi = detail::vkInit<VkBufferViewCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO);
      vi.buffer = buffer_;
      vi.format = VK_FORMAT_R32G32B32A32_UINT;
      vi.offset = 0;
      vi.range = texel_bytes_;
      SUMA_VK(vkCreateBufferView(ctx.device(), &vi, nullptr, &texel_view_));
    }
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

Buffer::Buffer(Buffer&& o) noexcept
    : ctx_(o.ctx_),
      buffer_(o.buffer_),
      memory_(o.memory_),
      size_(o.size_),
      mapped_(o.mapped_),
      texel_view_(o.texel_view_),
      texel_bytes_(o.texel_bytes_),
      name_(std::move(o.name_)) {
  o.texel_view_ = VK_NULL_HANDLE;
  o.buffer_ = VK_NULL_HANDLE;
  o.memory_ = VK_NULL_HANDLE;
  o.mapped_ = nullptr;
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = o.ctx_;
    buffer_ = o.buffer_;
    memory_ = o.memory_;
    size_ = o.size_;
    mapped_ = o.mapped_;
    texel_view_ = o.texel_view_;
    texel_bytes_ = o.texel_bytes_;
    name_ = std::move(o.name_);
    o.texel_view_ = VK_NULL_HANDLE;
    o.buffer_ = VK_NULL_HANDLE;
    o.memory_ = VK_NULL_HANDLE;
    o.mapped_ = nullptr;
  }
  return *this;
}

void Buffer::release() {
  if (!ctx_) return;
  if (texel_view_) vkDestroyBufferView(ctx_->device(), texel_view_, nullptr);
  texel_view_ = VK_NULL_HANDLE;
  if (mapped_) vkUnmapMemory(ctx_->device(), memory_);
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

void Buffer::checkRange(VkDeviceSize bytes, VkDeviceSize offset, const char* what) const {
  if (offset > size_ || bytes > size_ - offset) {
    throw VulkanError(std::string(what) + " of " + std::to_string(bytes) + " bytes at offset " +
                      std::to_string(offset) + " overruns buffer '" + name_ + "' (" + std::to_string(size_) +
                      " bytes)");
  }
}

void Buffer::upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
  checkRange(bytes, offset, "upload");
  if (bytes == 0) return;
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    return;
  }
  Buffer staging(*ctx_, bytes, MemoryUsage::HostUpload, name_ + " (staging)", TexelView::None);
  staging.upload(data, bytes);
  CommandBuffer cmd(*ctx_);
  cmd.begin();
  cmd.copy(staging, *this, bytes, 0, offset);
  cmd.end();
  cmd.submitAndWait();
}

void Buffer::download(void* data, VkDeviceSize bytes, VkDeviceSize offset) const {
  checkRange(bytes, offset, "download");
  if (bytes == 0) return;
  if (mapped_) {
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  Buffer staging(*ctx_, bytes, MemoryUsage::HostReadback, name_ + " (staging)", TexelView::None);
  CommandBuffer cmd(*ctx_);
  cmd.begin();
  cmd.copy(*this, staging, bytes, offset, 0);
  cmd.barrier();
  cmd.end();
  cmd.submitAndWait();
  staging.download(data, bytes);
}

}  // namespace suma::gpu
