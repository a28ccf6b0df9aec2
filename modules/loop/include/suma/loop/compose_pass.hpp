#pragma once
// Paper step 4 on the GPU: the composed view of the map-based loop check (shaders/loop/compose.comp).
#include <cstdint>

#include "suma/gpu/pipeline.hpp"

namespace suma::loop {

class ComposePass {
 public:
  explicit ComposePass(const gpu::Context& ctx);
  /// composed = active where the active view has a vertex and normal, else inactive; `pixels` vec4s each.
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& active_vertices, const gpu::Buffer& active_normals,
              const gpu::Buffer& inactive_vertices, const gpu::Buffer& inactive_normals,
              gpu::Buffer& composed_vertices, gpu::Buffer& composed_normals, std::uint32_t pixels) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace suma::loop
