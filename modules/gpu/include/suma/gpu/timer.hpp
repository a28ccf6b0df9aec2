#pragma once
// GPU time per named pass from timestamp queries.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

namespace suma::gpu {

class CommandBuffer;
class Context;

class GpuTimer {
 public:
  explicit GpuTimer(const Context& ctx, std::uint32_t max_scopes = 32);
  ~GpuTimer();
  GpuTimer(const GpuTimer&) = delete;
  GpuTimer& operator=(const GpuTimer&) = delete;

  /// Resets the queries; record once per command buffer, before the first scope.
  void reset(CommandBuffer& cmd);
  void begin(CommandBuffer& cmd, const std::string& name);
  void end(CommandBuffer& cmd);
  /// Milliseconds per scope, in recording order; call after the submission completed.
  std::vector<std::pair<std::string, double>> read() const;

 private:
  const Context* ctx_;
  std::uint32_t max_scopes_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  std::vector<std::string> names_;
  bool open_ = false;
};

}  // namespace suma::gpu
