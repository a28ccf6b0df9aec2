#include "suma/gpu/error.hpp"

namespace suma::gpu {

VulkanError::VulkanError(const std::string& what, VkResult result) : Error(what), result_(result) {}

const char* resultName(VkResult r) {
  switch (r) {
#define SUMA_CASE(x) \
  case x:            \
    return #x;
    SUMA_CASE(VK_SUCCESS)
    SUMA_CASE(VK_NOT_READY)
    SUMA_CASE(VK_TIMEOUT)
    SUMA_CASE(VK_EVENT_SET)
    SUMA_CASE(VK_EVENT_RESET)
    SUMA_CASE(VK_INCOMPLETE)
    SUMA_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    SUMA_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SUMA_CASE(VK_ERROR_INITIALIZATION_FAILED)
    SUMA_CASE(VK_ERROR_DEVICE_LOST)
    SUMA_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    SUMA_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    SUMA_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    SUMA_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    SUMA_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    SUMA_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    SUMA_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    SUMA_CASE(VK_ERROR_FRAGMENTED_POOL)
    SUMA_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    SUMA_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    SUMA_CASE(VK_ERROR_FRAGMENTATION)
    SUMA_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    SUMA_CASE(VK_ERROR_UNKNOWN)
#undef SUMA_CASE
    default:
      return "VkResult(unnamed)";
  }
}

void check(VkResult r, const char* call) {
  if (r != VK_SUCCESS) {
    throw VulkanError(std::string(call) + " failed: " + resultName(r) + " (" + std::to_string(r) + ")", r);
  }
}

}  // namespace suma::gpu
