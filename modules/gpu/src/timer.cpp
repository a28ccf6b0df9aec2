#include "suma/gpu/timer.hpp"

#include "suma/gpu/commands.hpp"
#include "suma/gpu/context.hpp"
#include "suma/gpu/error.hpp"
#include "vk_init.hpp"

namespace suma::gpu {

GpuTimer::GpuTimer(const Context& ctx, std::uint32_t max_scopes) : ctx_(&ctx), max_scopes_(max_scopes) {
  auto qi = detail::vkInit<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
  qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
  qi.queryCount = 2 * max_scopes;
  SUMA_VK(vkCreateQueryPool(ctx.device(), &qi, nullptr, &pool_));
}

GpuTimer::~GpuTimer() {
  if (pool_) vkDestroyQueryPool(ctx_->device(), pool_, nullptr);
}

void GpuTimer::reset(CommandBuffer& cmd) {
  vkCmdResetQueryPool(cmd.handle(), pool_, 0, 2 * max_scopes_);
  names_.clear();
  open_ = false;
}

void GpuTimer::begin(CommandBuffer& cmd, const std::string& name) {
  if (open_) throw VulkanError("GpuTimer: scope '" + names_.back() + "' is still open");
  if (names_.size() >= max_scopes_)
    throw VulkanError("GpuTimer: more than " + std::to_string(max_scopes_) + " scopes");
  const auto q = static_cast<std::uint32_t>(2 * names_.size());
  vkCmdWriteTimestamp(cmd.handle(), VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_, q);
  names_.push_back(name);
  open_ = true;
}

void GpuTimer::end(CommandBuffer& cmd) {
  if (!open_) throw VulkanError("GpuTimer: end() without begin()");
  const auto q = static_cast<std::uint32_t>(2 * names_.size() - 1);
  vkCmdWriteTimestamp(cmd.handle(), VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, q);
  open_ = false;
}

std::vector<std::pair<std::string, double>> GpuTimer::read() const {
  std::vector<std::pair<std::string, double>> out;
  if (names_.empty()) return out;
  if (open_) throw VulkanError("GpuTimer: scope '" + names_.back() + "' was never ended");
  std::vector<std::uint64_t> ticks(2 * names_.size());
  SUMA_VK(vkGetQueryPoolResults(ctx_->device(), pool_, 0, static_cast<std::uint32_t>(ticks.size()),
                                ticks.size() * sizeof(std::uint64_t), ticks.data(), sizeof(std::uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  const std::uint64_t mask = ctx_->timestampMask();
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const std::uint64_t dt = ((ticks[2 * i + 1] & mask) - (ticks[2 * i] & mask)) & mask;
    out.emplace_back(names_[i], static_cast<double>(dt) * ctx_->timestampPeriodNs() * 1e-6);
  }
  return out;
}

void GpuTimer::scope(CommandBuffer& cmd, const std::string& name, const std::function<void()>& record) {
  begin(cmd, name);
  record();
  cmd.barrier();
  end(cmd);
}

std::vector<std::pair<std::string, double>> submitTimed(CommandBuffer& cmd, GpuTimer& timer,
                                                        const std::function<void()>& record) {
  cmd.begin();
  timer.reset(cmd);
  record();
  cmd.end();
  cmd.submitAndWait();
  return timer.read();
}

double submitTimed(CommandBuffer& cmd, GpuTimer& timer, const std::string& name,
                   const std::function<void()>& record) {
  return submitTimed(cmd, timer, [&] { timer.scope(cmd, name, record); }).front().second;
}

}  // namespace suma::gpu
