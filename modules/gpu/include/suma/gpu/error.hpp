#pragma once
#include <string>

#include <vulkan/vulkan.h>

#include "suma/core/errors.hpp"

namespace suma::gpu {

/// A failed Vulkan call, or a device that lacks what suma needs.
class VulkanError : public Error {
 public:
  VulkanError(const std::string& what, VkResult result = VK_ERROR_UNKNOWN);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

/// "VK_ERROR_OUT_OF_DEVICE_MEMORY" etc.
const char* resultName(VkResult r);

/// Throws VulkanError("<call> failed: <result>") unless `r` is VK_SUCCESS.
void check(VkResult r, const char* call);

}  // namespace suma::gpu

/// Checks a Vulkan call and names it in the error.
#define SUMA_VK(call) ::suma::gpu::check((call), #call)
