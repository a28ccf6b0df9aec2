#pragma once
#include <Eigen/Geometry>

#include "suma/shaders/layouts.hpp"

namespace suma::preprocess {

/// Motion within a sweep for deskewing (see ProjectParams in layouts.h, decision 113): the sensor's
/// motion over one scan interval, (v, w) of its twist, in the sensor frame. Off: points are taken as
/// measured. Times: each point's time after the scan's (Scan::time_offset_s) over interval_s gives
/// its share of the motion; azimuth: its clockwise angle from forward over a full turn.
struct Deskew {
  enum class Mode { Off, Azimuth, Times };
  Mode mode = Mode::Off;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
  double interval_s = 0.1;  ///< the time the motion above spans (Times)
};

/// The mode's value in ProjectParams::deskew_v.w (SUMA_DESKEW_*).
float deskewModeValue(Deskew::Mode m);

/// The deskew part of the projection push constants.
void setDeskew(shaders::glsl::ProjectParams& p, const Deskew& d);

}  // namespace suma::preprocess
