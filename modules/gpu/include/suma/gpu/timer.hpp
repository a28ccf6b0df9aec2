#pragma once
// GPU time per named pass from timestamp queries.
#include <cstdint>
#include <functional>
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
  /// A scope `name` around what `record` records, with a barrier before its end (the scope ends
  /// when the work is done, and the next pass sees its writes).
  void scope(CommandBuffer& cmd, const std::string& name, const std::function<void()>& record);

 private:
  const Context* ctx_;
  std::uint32_t max_scopes_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  std::vector<std::string> names_;
  bool open_ = false;
};

/// One timed host round trip: begins `cmd`, resets `timer`, runs `record` (which opens the scopes,
/// e.g. with timer.scope), ends, submits, waits, and returns the scopes' milliseconds in recording
/// order. `cmd` and `timer` are free again afterwards.
std::vector<std::pair<std::string, double>> submitTimed(CommandBuffer& cmd, GpuTimer& timer,
                                                        const std::function<void()>& record);

/// The same with one scope `name` around `record`: its GPU milliseconds.
double submitTimed(CommandBuffer& cmd, GpuTimer& timer, const std::string& name,
                   const std::function<void()>& record);

}  // namespace suma::gpu
