#include "suma/gpu/context.hpp"

#include <cstdlib>
#include <cstring>
#include <iostream>

#include "device_select.hpp"
#include "suma/gpu/error.hpp"
#include "vk_init.hpp"

namespace suma::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  const char* level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  std::string msg = std::string("[vulkan ") + level + "] " + (data && data->pMessage ? data->pMessage : "");
  static_cast<Context*>(user)->recordMessage(msg);
  return VK_FALSE;
}

bool layerAvailable(const char* name) {
  std::uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers) {
    if (std::strcmp(l.layerName, name) == 0) return true;
  }
  return false;
}

bool envFlag(const char* name, bool fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  return !(std::strcmp(v, "0") == 0 || std::strcmp(v, "false") == 0 || std::strcmp(v, "off") == 0);
}

VkInstance createInstance(bool validation, VkDebugUtilsMessengerCreateInfoEXT* messenger_info) {
  auto app = detail::vkInit<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "suma";
  app.pEngineName = "suma";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    if (!layerAvailable(kValidationLayer)) {
      throw VulkanError(std::string("validation requested but ") + kValidationLayer +
                            " is not installed (Debian: apt-get install vulkan-validationlayers)",
                        VK_ERROR_LAYER_NOT_PRESENT);
    }
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  auto ci = detail::vkInit<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  ci.pNext = validation ? messenger_info : nullptr;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    throw VulkanError("no Vulkan driver found (Debian: apt-get install mesa-vulkan-drivers)", r);
  }
  check(r, "vkCreateInstance");
  return instance;
}

// Pins the loader to lavapipe's ICD when lavapipe is wanted and the user has not chosen drivers:
// instance creation then skips probing other drivers (~15 ms instead of ~25-110 ms).
void pinLavapipeIfWanted(const std::string& selector) {
  if (selector != "lavapipe" || std::getenv("VK_DRIVER_FILES") || std::getenv("VK_ICD_FILENAMES")) return;
  const std::string icd = detail::lavapipeIcdFile();
  if (!icd.empty()) setenv("VK_DRIVER_FILES", icd.c_str(), 0);
}

}  // namespace

ContextOptions ContextOptions::fromEnvironment() {
  ContextOptions o;
  if (const char* d = std::getenv("SUMA_VK_DEVICE"); d && *d) o.device = d;
  o.validation = envFlag("SUMA_VK_VALIDATION", false);
  return o;
}

Context::Context(const ContextOptions& options) : validation_(options.validation) {
  pinLavapipeIfWanted(options.device);
  auto mi = detail::vkInit<VkDebugUtilsMessengerCreateInfoEXT>(
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  mi.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mi.pfnUserCallback = onDebugMessage;
  mi.pUserData = this;
  instance_ = createInstance(validation_, &mi);
  try {
    if (validation_) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      SUMA_VK(create(instance_, &mi, nullptr, &messenger_));
      set_name_ = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
          vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
    }
    const auto candidates = detail::enumerateCandidates(instance_);
    const detail::Candidate& chosen = detail::selectDevice(candidates, options.device);
    physical_ = chosen.handle;
    info_ = chosen.info;
    queue_family_ = chosen.queue_family;

    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(physical_, &props);
    limits_ = props.limits;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    std::uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, families.data());
    const std::uint32_t bits = families[queue_family_].timestampValidBits;
    timestamp_mask_ = bits >= 64 ? ~0ull : ((1ull << bits) - 1);

    const float priority = 1.0f;
    auto qi = detail::vkInit<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
    qi.queueFamilyIndex = queue_family_;
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;
    auto f12 = detail::vkInit<VkPhysicalDeviceVulkan12Features>(
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
    f12.shaderBufferInt64Atomics = VK_TRUE;
    auto f2 = detail::vkInit<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12);
    f2.features.shaderInt64 = VK_TRUE;
    const char* device_exts[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    auto di = detail::vkInit<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
    di.pNext = &f2;
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = 1;
    di.ppEnabledExtensionNames = device_exts;
    SUMA_VK(vkCreateDevice(physical_, &di, nullptr, &device_));
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    cmdPushDescriptorSet = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
        vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));
    if (!cmdPushDescriptorSet) throw VulkanError("vkCmdPushDescriptorSetKHR not available");
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
}

void Context::recordMessage(const std::string& msg) {
  {
    std::lock_guard<std::mutex> lock(messages_mutex_);
    messages_.push_back(msg);
  }
  std::cerr << msg << '\n';  // validation was asked for: its findings are shown
}

std::size_t Context::validationMessageCount() const {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  return messages_.size();
}

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  return messages_;
}

void Context::setName(VkObjectType type, std::uint64_t handle, const char* name) const {
  if (!set_name_ || !name) return;
  auto ni = detail::vkInit<VkDebugUtilsObjectNameInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT);
  ni.objectType = type;
  ni.objectHandle = handle;
  ni.pObjectName = name;
  set_name_(device_, &ni);
}

std::string loaderVersion() {
  std::uint32_t v = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&v);
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

std::vector<DeviceInfo> Context::listDevices() {
  VkInstance instance = createInstance(false, nullptr);
  std::vector<DeviceInfo> out;
  try {
    for (const auto& c : detail::enumerateCandidates(instance)) out.push_back(c.info);
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

}  // namespace suma::gpu
