#pragma once
// Paper step 3 on the GPU: one linearisation of the point-to-plane error (shaders/odometry/icp.comp).
#include <cstdint>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/odometry/odometry_config.hpp"

namespace suma::odometry {

class IcpPass {
 public:
  explicit IcpPass(const gpu::Context& ctx);

  /// Workgroups (partial-sum blocks) a dispatch over `geometry` writes.
  static std::uint32_t groups(const SensorGeometry& geometry);

  /// Records the linearisation at T_model_data; `sums` receives groups() blocks of SUMA_ICP_SUMS floats.
  void record(gpu::CommandBuffer& cmd, const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
              const gpu::Buffer& model_vertices, const gpu::Buffer& model_normals, gpu::Buffer& sums,
              const SensorGeometry& model_geometry, const Eigen::Isometry3d& T_model_data,
              const OdometryConfig& config) const;

 private:
  gpu::ComputePipeline pipeline_;
};

}  // namespace suma::odometry
