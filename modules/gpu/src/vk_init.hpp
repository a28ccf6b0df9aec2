#pragma once
// Zero-initialised Vulkan structs with their sType set (keeps -Wmissing-field-initializers quiet).
#include <vulkan/vulkan.h>

namespace suma::gpu::detail {

template <typename T>
T vkInit(VkStructureType type, void* next = nullptr) {
  T s{};
  s.sType = type;
  s.pNext = next;
  return s;
}

}  // namespace suma::gpu::detail
