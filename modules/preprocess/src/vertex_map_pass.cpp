#include "suma/preprocess/vertex_map_pass.hpp"

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

using shaders::glsl::ProjectParams;

VertexMapPass::VertexMapPass(const gpu::Context& ctx)
    : pipeline_(ctx, "preprocess/vertex_map", 5, sizeof(ProjectParams), gpu::texelBindings(0, 1)) {}

void VertexMapPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& points, const gpu::Buffer& times,
                           const gpu::Buffer& keys, gpu::Buffer& vertices, gpu::Buffer& indices,
                           const SensorGeometry& geometry, const Deskew& deskew) const {
  ProjectParams p{};
  setDeskew(p, deskew);
  p.image = gpu::toGpu(geometry);
  pipeline_.dispatch(cmd, {&points, &keys, &vertices, &indices, &times}, p,
                     gpu::ComputePipeline::groups(p.image.width, SUMA_WG_2D_X),
                     gpu::ComputePipeline::groups(p.image.height, SUMA_WG_2D_Y));
}

}  // namespace suma::preprocess
