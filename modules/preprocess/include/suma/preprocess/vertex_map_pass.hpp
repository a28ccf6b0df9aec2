#pragma once
// Paper step 2b on the GPU: per-pixel keys -> vertex map (x, y, z, range) and index map.
#include <cstdint>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

class VertexMapPass {
 public:
  explicit VertexMapPass(const gpu::Context& ctx);

  /// Records: each pixel's winning point (deskewed as the projection did; `times` one float per
  /// point) into `vertices` and its index into `indices`.
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& points, const gpu::Buffer& times,
              const gpu::Buffer& keys, gpu::Buffer& vertices, gpu::Buffer& indices,
              const SensorGeometry& geometry, const Deskew& deskew = {}) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace suma::preprocess
