#include "suma/preprocess/normal_map_pass.hpp"

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

using shaders::glsl::PixelParams;

NormalMapPass::NormalMapPass(const gpu::Context& ctx)
    : pipeline_(ctx, "preprocess/normal_map", 2, sizeof(PixelParams), gpu::texelBindings(0)) {}

void NormalMapPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& vertices, gpu::Buffer& normals,
                           const SensorGeometry& geometry) const {
  PixelParams p{};
  p.image = gpu::toGpu(geometry);
  pipeline_.dispatch(cmd, {&vertices, &normals}, p, gpu::ComputePipeline::groups(p.image.width, SUMA_WG_2D_X),
                     gpu::ComputePipeline::groups(p.image.height, SUMA_WG_2D_Y));
}

}  // namespace suma::preprocess
