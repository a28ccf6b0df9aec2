#pragma once
// A storage buffer with its own memory allocation. Buffers are few and large in suma (point lists,
// images, the surfel map), so one allocation per buffer is fine.
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace suma::gpu {

class Context;

enum class MemoryUsage {
  DeviceLocal,  ///< fastest for the GPU; mapped directly where also host-visible (lavapipe, ReBAR)
  HostUpload,   ///< host-visible, coherent: written by the CPU every frame
  HostReadback  ///< host-visible, coherent, cached where possible: read by the CPU
};

/// Whether a buffer gets its texel view (texelView()): every buffer a shader reads does; the
/// staging buffers of upload() / download() only take part in copies.
enum class TexelView { Create, None };

class Buffer {
 public:
  Buffer(const Context& ctx, VkDeviceSize bytes, MemoryUsage usage, const std::string& name,
         TexelView texel_view = TexelView::Create);
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  const std::string& name() const { return name_; }
  bool hostVisible() const { return mapped_ != nullptr; }
  /// A uniform texel buffer view of the whole buffer as RGBA32UI texels (16 bytes each), for
  /// shaders that read through texelFetch (cheaper than storage-buffer loads on lavapipe:
  /// docs/decisions.md 36). The allocation is rounded up to whole texels for it. Null with
  /// TexelView::None.
  VkBufferView texelView() const { return texel_view_; }
  /// Bytes the texel view covers: the size rounded up to whole texels, or less where that exceeds
  /// maxTexelBufferElements (a texel binding of such a buffer is an error).
  VkDeviceSize texelBytes() const { return texel_bytes_; }

  /// Copies host data in (directly when mapped, else through a staging buffer and a blocking copy).
  void upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
  /// Copies device data out; the GPU work that wrote it must have completed.
  void download(void* data, VkDeviceSize bytes, VkDeviceSize offset = 0) const;

  template <typename T>
  void uploadVector(const std::vector<T>& v) {
    upload(v.data(), sizeof(T) * v.size());
  }
  template <typename T>
  std::vector<T> downloadVector(std::size_t count) const {
    std::vector<T> v(count);
    download(v.data(), sizeof(T) * count);
    return v;
  }

 private:
  void release();
  void checkRange(VkDeviceSize bytes, VkDeviceSize offset, const char* what) const;

  const Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  VkBufferView texel_view_ = VK_NULL_HANDLE;
  VkDeviceSize texel_bytes_ = 0;
  std::string name_;
};

}  // namespace suma::gpu
