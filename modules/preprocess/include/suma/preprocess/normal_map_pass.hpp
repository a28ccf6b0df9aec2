#pragma once
// Paper step 2c on the GPU: vertex map -> normal map.
#include "suma/core/sensor.hpp"
#include "suma/gpu/pipeline.hpp"

namespace suma::preprocess {

class NormalMapPass {
 public:
  explicit NormalMapPass(const gpu::Context& ctx);

  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& vertices, gpu::Buffer& normals,
              const SensorGeometry& geometry) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace suma::preprocess
