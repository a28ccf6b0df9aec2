#pragma once
// CPU reference of shaders/odometry/icp.comp (same association, weights and Jacobian), in double.
#include <Eigen/Geometry>

#include "suma/core/range_image.hpp"
#include "suma/core/sensor.hpp"
#include "suma/odometry/gauss_newton.hpp"
#include "suma/odometry/odometry_config.hpp"

namespace suma::odometry {

/// The point-to-plane residual of one pair and its Jacobian w.r.t. the left perturbation exp(xi) T.
double pointToPlane(const Eigen::Vector3d& q, const Eigen::Vector3d& model_point,
                    const Eigen::Vector3d& model_normal, Vector6d* jacobian = nullptr);

NormalEquations linearizeCpu(const RangeImage& data, const RangeImage& model,
                             const SensorGeometry& model_geometry, const Eigen::Isometry3d& T_model_data,
                             const OdometryConfig& config);

}  // namespace suma::odometry
