#include "suma/odometry/icp_pass.hpp"

#include <cmath>

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"

namespace suma::odometry {

using shaders::glsl::IcpParams;

IcpPass::IcpPass(const gpu::Context& ctx)
    : pipeline_(ctx, "odometry/icp", 5, sizeof(IcpParams), gpu::texelBindings(0, 1, 2, 3)) {}

std::uint32_t IcpPass::groups(const SensorGeometry& g) {
  return gpu::ComputePipeline::groups(static_cast<std::uint32_t>(g.width * g.height),
                                      SUMA_ICP_WG * SUMA_ICP_PIXELS);
}

void IcpPass::record(gpu::CommandBuffer& cmd, const gpu::Buffer& data_vertices,
                     const gpu::Buffer& data_normals, const gpu::Buffer& model_vertices,
                     const gpu::Buffer& model_normals, gpu::Buffer& sums,
                     const SensorGeometry& model_geometry, const Eigen::Isometry3d& T_model_data,
                     const OdometryConfig& config) const {
  IcpParams p{};
  p.T_model_data = gpu::toGpu(T_model_data);
  p.image = gpu::toGpu(model_geometry);
  p.max_distance_m = static_cast<float>(config.max_distance_m);
  p.min_normal_cos = static_cast<float>(std::cos(config.max_normal_angle_deg * M_PI / 180.0));
  p.huber_k = static_cast<float>(config.huber_k);
  pipeline_.dispatch(cmd, {&data_vertices, &data_normals, &model_vertices, &model_normals, &sums}, p,
                     groups(model_geometry));
}

}  // namespace suma::odometry
