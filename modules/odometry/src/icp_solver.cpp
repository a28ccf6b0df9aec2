#include "suma/odometry/icp_solver.hpp"

#include <cmath>

#include "suma/core/se3.hpp"
#include "suma/shaders/layouts.h"

namespace suma::odometry {

const char* toString(IcpStatus s) {
  switch (s) {
    case IcpStatus::Converged:
      return "converged";
    case IcpStatus::MaxIterations:
      return "max_iterations";
    case IcpStatus::Degenerate:
      return "degenerate";
    case IcpStatus::Lost:
      return "lost";
  }
  return "?";
}

IcpSolver::IcpSolver(const gpu::Context& ctx, const SensorGeometry& geometry, const OdometryConfig& config)
    : config_(config),
      geometry_(geometry),
      pass_(ctx),
      groups_(IcpPass::groups(geometry)),
      sums_(ctx, VkDeviceSize(groups_) * SUMA_ICP_SUMS * sizeof(float), gpu::MemoryUsage::HostReadback,
            "icp sums"),
      cmd_(ctx),
      timer_(ctx, 2),
      host_sums_(static_cast<std::size_t>(groups_) * SUMA_ICP_SUMS) {}

NormalEquations IcpSolver::linearize(const gpu::Buffer& dv, const gpu::Buffer& dn, const gpu::Buffer& mv,
                                     const gpu::Buffer& mn, const Eigen::Isometry3d& T, double* gpu_ms) {
  const double ms = gpu::submitTimed(
      cmd_, timer_, "icp", [&] { pass_.record(cmd_, dv, dn, mv, mn, sums_, geometry_, T, config_); });
  if (gpu_ms) *gpu_ms += ms;
  sums_.download(host_sums_.data(), host_sums_.size() * sizeof(float));
  return sumPartials(host_sums_.data(), groups_);
}

IcpResult IcpSolver::solve(const gpu::Buffer& dv, const gpu::Buffer& dn, const gpu::Buffer& mv,
                           const gpu::Buffer& mn, const Eigen::Isometry3d& initial) {
  IcpResult res;
  res.T_model_data = initial;
  res.status = IcpStatus::MaxIterations;
  NormalEquations eq;
  for (std::uint32_t it = 0; it < config_.max_iterations; ++it) {
    eq = linearize(dv, dn, mv, mn, res.T_model_data, &res.gpu_ms);
    res.iterations = it + 1;
    if (eq.valid <= 0.0 || eq.inliers < config_.min_inlier_ratio * eq.valid || eq.inliers < 6.0) {
      res.status = IcpStatus::Lost;
      break;
    }
    const Vector6d xi = solveStep(eq);
    res.T_model_data = orthonormalised(se3Exp(xi) * res.T_model_data);
    if (xi.head<3>().norm() + xi.tail<3>().norm() < config_.convergence) {
      res.status = IcpStatus::Converged;
      break;
    }
  }
  res.inliers = eq.inliers;
  res.valid = eq.valid;
  res.rms_residual_m = eq.inliers > 0.0 ? std::sqrt(eq.sq_error / eq.inliers) : 0.0;
  res.condition = conditionRatio(eq);
  res.information = eq.H;
  if (res.status != IcpStatus::Lost && res.condition < config_.degenerate_ratio)
    res.status = IcpStatus::Degenerate;
  return res;
}

}  // namespace suma::odometry
