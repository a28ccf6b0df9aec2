#pragma once
#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::preprocess {

/// The image geometry as the shaders see it (float, radians).
shaders::glsl::ImageGeometry toGpu(const SensorGeometry& g);

/// A rigid transform as a column-major float mat4 for push constants.
shaders::glsl::mat4 toGpu(const Eigen::Isometry3d& T);

}  // namespace suma::preprocess
