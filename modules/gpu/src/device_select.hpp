#pragma once
// Physical-device discovery and the choice among them (internal to the gpu module).
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "suma/gpu/context.hpp"

namespace suma::gpu::detail {

struct Candidate {
  VkPhysicalDevice handle = VK_NULL_HANDLE;
  DeviceInfo info;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  bool is_lavapipe = false;
  std::uint32_t queue_family = 0;
};

/// All devices of `instance`, each checked against suma's requirements.
std::vector<Candidate> enumerateCandidates(VkInstance instance);

/// Picks by `selector` (see ContextOptions::device); throws VulkanError listing the devices otherwise.
const Candidate& selectDevice(const std::vector<Candidate>& candidates, const std::string& selector);

/// Path of Mesa's lavapipe ICD file if installed, else "".
std::string lavapipeIcdFile();

}  // namespace suma::gpu::detail
