#pragma once
// The Vulkan instance, device and compute queue (headless; no window system is touched).
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace suma::gpu {

struct ContextOptions {
  /// "lavapipe" (default: Mesa's CPU driver, present everywhere), "auto" (discrete > integrated >
  /// virtual > CPU), a device index as printed by `suma info`, or part of a device name.
  std::string device = "lavapipe";
  /// Enable VK_LAYER_KHRONOS_validation and count its messages.
  bool validation = false;

  /// Defaults overlaid with SUMA_VK_DEVICE and SUMA_VK_VALIDATION (0/1) from the environment.
  static ContextOptions fromEnvironment();
};

/// What `suma info` prints about a device.
struct DeviceInfo {
  std::uint32_t index = 0;
  std::string name;
  std::string type;  ///< "discrete", "integrated", "virtual", "cpu", "other"
  std::string driver_name;
  std::string driver_info;
  std::string api_version;
  bool suitable = false;
  std::string unsuitable_reason;
};

/// The Vulkan loader's instance version, "1.3.239".
std::string loaderVersion();

class Context {
 public:
  explicit Context(const ContextOptions& options = ContextOptions::fromEnvironment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queueFamily() const { return queue_family_; }
  const DeviceInfo& info() const { return info_; }
  const VkPhysicalDeviceLimits& limits() const { return limits_; }
  const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memory_; }
  /// Nanoseconds per timestamp tick, and the mask of valid timestamp bits.
  double timestampPeriodNs() const { return limits_.timestampPeriod; }
  std::uint64_t timestampMask() const { return timestamp_mask_; }
  bool validationEnabled() const { return validation_; }

  /// Warnings and errors reported by the validation layer so far (thread-safe).
  std::size_t validationMessageCount() const;
  std::vector<std::string> validationMessages() const;

  /// Gives a Vulkan object a name that validation messages will show (no-op without validation).
  void setName(VkObjectType type, std::uint64_t handle, const char* name) const;

  PFN_vkCmdPushDescriptorSetKHR cmdPushDescriptorSet = nullptr;

  /// Every Vulkan device of this machine, with the reason it is unusable where it is.
  static std::vector<DeviceInfo> listDevices();

  /// Called by the debug messenger.
  void recordMessage(const std::string& msg);

 private:
  void release();

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  DeviceInfo info_;
  VkPhysicalDeviceLimits limits_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  std::uint64_t timestamp_mask_ = ~0ull;
  bool validation_ = false;
  PFN_vkSetDebugUtilsObjectNameEXT set_name_ = nullptr;
  mutable std::mutex messages_mutex_;
  std::vector<std::string> messages_;
};

}  // namespace suma::gpu
