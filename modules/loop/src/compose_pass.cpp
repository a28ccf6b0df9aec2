#include "suma/loop/compose_pass.hpp"

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::loop {

using shaders::glsl::ComposeParams;

ComposePass::ComposePass(const gpu::Context& ctx)
    : pipeline_(ctx, "loop/compose", 6, sizeof(ComposeParams), gpu::texelBindings(0, 1, 2, 3)) {}

void ComposePass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& active_vertices,
                         const gpu::Buffer& active_normals, const gpu::Buffer& inactive_vertices,
                         const gpu::Buffer& inactive_normals, gpu::Buffer& composed_vertices,
                         gpu::Buffer& composed_normals, std::uint32_t pixels) const {
  ComposeParams p{};
  p.pixels = pixels;
  pipeline_.dispatch(cmd,
                     {&active_vertices, &active_normals, &inactive_vertices, &inactive_normals,
                      &composed_vertices, &composed_normals},
                     p, gpu::ComputePipeline::groups(pixels, SUMA_WG_1D));
}

}  // namespace suma::loop
