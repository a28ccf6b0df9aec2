#include "suma/preprocess/projection_pass.hpp"

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

using shaders::glsl::ProjectParams;

ProjectionPass::ProjectionPass(const gpu::Context& ctx)
    : pipeline_(ctx, "preprocess/project", 4, sizeof(ProjectParams), gpu::texelBindings(0, 2)) {}

void ProjectionPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& points, const gpu::Buffer& times,
                            std::uint32_t num_points, gpu::Buffer& keys, const SensorGeometry& geometry,
                            const Deskew& deskew) const {
  ProjectParams p{};
  setDeskew(p, deskew);
  p.image = gpu::toGpu(geometry);
  p.num_points = num_points;
  cmd.fill(keys, 0xFFFFFFFFu);
  cmd.barrier();
  pipeline_.dispatch(cmd, {&points, &keys, &keys, &times}, p,
                     gpu::ComputePipeline::groups(num_points, SUMA_WG_1D));
}

}  // namespace suma::preprocess
