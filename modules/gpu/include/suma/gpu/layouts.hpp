#pragma once
// Host values in the GPU layouts of shaders/include/suma/shaders/layouts.h: every pass that fills
// push constants or buffers with geometry or transforms converts through these (one float rounding),
// and the CPU twin of the shared projection (projection.glsl) that the CPU references of
// preprocess, mapping and odometry use.
#include <optional>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::gpu {

/// The image geometry as the shaders see it (float, radians).
shaders::glsl::ImageGeometry toGpu(const SensorGeometry& g);

/// A rigid transform as a column-major float mat4 (push constants, pose buffers).
shaders::glsl::mat4 toGpu(const Eigen::Isometry3d& T);

struct PixelHit {
  int u, v;
  float range_m;
};

/// Pixel of a point (shaders/include/suma/shaders/projection.glsl, the same float arithmetic);
/// nullopt outside range or FOV.
std::optional<PixelHit> projectPoint(const Eigen::Vector3f& p, const SensorGeometry& g);

}  // namespace suma::gpu
