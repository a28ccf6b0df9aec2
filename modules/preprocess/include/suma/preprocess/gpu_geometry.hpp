#pragma once
#include <Eigen/Geometry>

#include "suma/shaders/layouts.hpp"

namespace suma::preprocess {

/// Motion within a sweep for deskewing (see ProjectParams in layouts.h): the sensor's motion over
/// one sweep, (v, w) of its twist, in the sensor frame. Disabled: points are taken as measured.
struct Deskew {
  bool enabled = false;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
};

/// The deskew part of the projection push constants.
void setDeskew(shaders::glsl::ProjectParams& p, const Deskew& d);

}  // namespace suma::preprocess
