#pragma once
// Gauss-Newton on SE(3) with the GPU linearisation: at most max_iterations dispatches, each one
// submission and a download of the partial sums (a few kB); the 6x6 solve runs on the host.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/odometry/gauss_newton.hpp"
#include "suma/odometry/icp_pass.hpp"

namespace suma::odometry {

enum class IcpStatus { Converged, MaxIterations, Degenerate, Lost };
const char* toString(IcpStatus s);

struct IcpResult {
  Eigen::Isometry3d T_model_data = Eigen::Isometry3d::Identity();
  IcpStatus status = IcpStatus::Lost;
  std::uint32_t iterations = 0;
  double inliers = 0.0;
  double valid = 0.0;
  double rms_residual_m = 0.0;              ///< over inliers, at the last linearisation
  double condition = 0.0;                   ///< conditionRatio() of the last system
  Matrix6d information = Matrix6d::Zero();  ///< J^T W J of the last linearisation (left perturbation)
  double gpu_ms = 0.0;                      ///< sum of the linearisation dispatches

  /// Inliers per valid data pixel (0 without any): how much of the scan supports the alignment.
  [[nodiscard]] double inlierRatio() const { return valid > 0.0 ? inliers / valid : 0.0; }
};

class IcpSolver {
 public:
  IcpSolver(const gpu::Context& ctx, const SensorGeometry& geometry, const OdometryConfig& config);

  /// Aligns the data maps (sensor frame) to the model maps (model view frame) from `initial`.
  IcpResult solve(const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
                  const gpu::Buffer& model_vertices, const gpu::Buffer& model_normals,
                  const Eigen::Isometry3d& initial);

  /// One linearisation at T (for tests against the CPU reference).
  NormalEquations linearize(const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
                            const gpu::Buffer& model_vertices, const gpu::Buffer& model_normals,
                            const Eigen::Isometry3d& T, double* gpu_ms = nullptr);

  const OdometryConfig& config() const { return config_; }

 private:
  OdometryConfig config_;
  SensorGeometry geometry_;
  IcpPass pass_;
  std::uint32_t groups_;
  gpu::Buffer sums_;
  gpu::CommandBuffer cmd_;
  gpu::GpuTimer timer_;
  std::vector<float> host_sums_;
};

}  // namespace suma::odometry
