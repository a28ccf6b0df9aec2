#include "device_select.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "suma/gpu/error.hpp"
#include "vk_init.hpp"

namespace suma::gpu::detail {

namespace {

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string versionString(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

// Empty when the device has everything suma needs, else what it lacks.
std::string checkRequirements(VkPhysicalDevice dev, const VkPhysicalDeviceProperties& props,
                              std::uint32_t& queue_family) {
  if (props.apiVersion < VK_API_VERSION_1_2) return "Vulkan 1.2 required";
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(dev, &n, families.data());
  bool found = false;
  for (std::uint32_t i = 0; i < n && !found; ++i) {
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && families[i].timestampValidBits > 0) {
      queue_family = i;
      found = true;
    }
  }
  if (!found) return "no compute queue with timestamp support";

  auto f12 =
      detail::vkInit<VkPhysicalDeviceVulkan12Features>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
  auto f2 = detail::vkInit<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12);
  vkGetPhysicalDeviceFeatures2(dev, &f2);
  if (!f2.features.shaderInt64) return "shaderInt64 not supported";
  if (!f12.shaderBufferInt64Atomics) return "shaderBufferInt64Atomics not supported";

  std::uint32_t ne = 0;
  vkEnumerateDeviceExtensionProperties(dev, nullptr, &ne, nullptr);
  std::vector<VkExtensionProperties> exts(ne);
  vkEnumerateDeviceExtensionProperties(dev, nullptr, &ne, exts.data());
  const bool push = std::any_of(exts.begin(), exts.end(), [](const VkExtensionProperties& e) {
    return std::string(e.extensionName) == VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME;
  });
  if (!push) return VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME " not supported";

  auto sub = detail::vkInit<VkPhysicalDeviceSubgroupProperties>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES);
  auto p2 = detail::vkInit<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &sub);
  vkGetPhysicalDeviceProperties2(dev, &p2);
  const VkSubgroupFeatureFlags need = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  if (!(sub.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || (sub.supportedOperations & need) != need) {
    return "subgroup arithmetic in compute shaders not supported";
  }
  if (sub.subgroupSize == 0 || 256 % sub.subgroupSize != 0) return "subgroup size must divide 256";
  return {};
}

int autoRank(const Candidate& c) {
  switch (c.type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

}  // namespace

std::vector<Candidate> enumerateCandidates(VkInstance instance) {
  std::uint32_t n = 0;
  SUMA_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devs(n);
  if (n > 0) SUMA_VK(vkEnumeratePhysicalDevices(instance, &n, devs.data()));
  std::vector<Candidate> out;
  for (std::uint32_t i = 0; i < n; ++i) {
    Candidate c;
    c.handle = devs[i];
    auto driver =
        detail::vkInit<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
    auto p2 =
        detail::vkInit<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver);
    vkGetPhysicalDeviceProperties2(devs[i], &p2);
    c.type = p2.properties.deviceType;
    c.is_lavapipe = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE;
    c.info.index = i;
    c.info.name = p2.properties.deviceName;
    c.info.type = typeName(c.type);
    c.info.driver_name = driver.driverName;
    c.info.driver_info = driver.driverInfo;
    c.info.api_version = versionString(p2.properties.apiVersion);
    c.info.unsuitable_reason = checkRequirements(devs[i], p2.properties, c.queue_family);
    c.info.suitable = c.info.unsuitable_reason.empty();
    out.push_back(c);
  }
  return out;
}

const Candidate& selectDevice(const std::vector<Candidate>& candidates, const std::string& selector) {
  auto describe = [&candidates]() {
    std::string s;
    for (const Candidate& c : candidates) {
      s += "\n  [" + std::to_string(c.info.index) + "] " + c.info.name + " (" + c.info.type + ", " +
           c.info.driver_name + ")" + (c.info.suitable ? "" : " unusable: " + c.info.unsuitable_reason);
    }
    return s.empty() ? std::string("\n  (none: is mesa-vulkan-drivers installed?)") : s;
  };
  const std::string sel = lower(selector);
  const Candidate* best = nullptr;
  if (sel == "auto") {
    for (const Candidate& c : candidates) {
      if (c.info.suitable && (!best || autoRank(c) < autoRank(*best))) best = &c;
    }
  } else if (!sel.empty() && std::all_of(sel.begin(), sel.end(), ::isdigit)) {
    const auto idx = std::stoul(sel);
    for (const Candidate& c : candidates) {
      if (c.info.index == idx) best = &c;
    }
  } else {
    const bool want_lavapipe = sel == "lavapipe" || sel == "cpu" || sel == "llvmpipe";
    for (const Candidate& c : candidates) {
      const bool match = want_lavapipe ? c.is_lavapipe : lower(c.info.name).find(sel) != std::string::npos;
      if (match && !best) best = &c;
    }
  }
  if (!best) {
    throw VulkanError("no Vulkan device matches '" + selector +
                      "' (SUMA_VK_DEVICE / --device); devices:" + describe());
  }
  if (!best->info.suitable) {
    throw VulkanError("Vulkan device '" + best->info.name +
                      "' cannot run suma: " + best->info.unsuitable_reason + "; devices:" + describe());
  }
  return *best;
}

std::string lavapipeIcdFile() {
  for (const char* p :
       {"/usr/share/vulkan/icd.d/lvp_icd.x86_64.json", "/usr/share/vulkan/icd.d/lvp_icd.aarch64.json",
        "/usr/share/vulkan/icd.d/lvp_icd.json"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}

}  // namespace suma::gpu::detail
