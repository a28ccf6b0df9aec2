#include "suma/gpu/commands.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

using shaders::glsl::ScanParams;

GroupScan::GroupScan(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/scan_groups", 2, sizeof(ScanParams), gpu::texelBindings(0)) {}

void GroupScan::record(gpu::CommandBuffer& cmd, const gpu::Buffer& counts, gpu::Buffer& offsets,
                       std::uint32_t num_items, std::uint32_t num_groups, std::uint32_t base) const {
  const ScanParams p{num_items, num_groups, base, 0};
  pipeline_.dispatch(cmd, {&counts, &offsets}, p, 1);
}

}  // namespace suma::mapping
