#pragma once
// Paper step 2a on the GPU: points -> per-pixel (range, index) keys, nearest point wins.
#include <cstdint>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

class ProjectionPass {
 public:
  explicit ProjectionPass(const gpu::Context& ctx);

  /// Records: clear `keys` (W*H uint64) to ~0, barrier, project `num_points` vec4 points of `points`
  /// after deskewing them (`times`: one float per point, read in Deskew::Mode::Times only).
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& points, const gpu::Buffer& times,
              std::uint32_t num_points, gpu::Buffer& keys, const SensorGeometry& geometry,
              const Deskew& deskew = {}) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace suma::preprocess
