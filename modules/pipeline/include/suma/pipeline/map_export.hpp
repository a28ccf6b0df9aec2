#pragma once
// The surfel map out: binary little-endian PLY with position, normal, radius, stability and times,
// in the world frame (each surfel moved by the current pose of the scan that created it).
#include <string>

#include "suma/core/trajectory.hpp"
#include "suma/mapping/surfel_map.hpp"

namespace suma::pipeline {

/// Writes the live surfels of `map`; returns how many. Throws suma::Error if the file cannot be written.
std::size_t writeSurfelPly(const std::string& path, const mapping::SurfelMap& map);

/// A top view (x right, y up) of the map's surfels, shaded by height, with `trajectory` in red, as
/// a PNG of at most max_side pixels on the longer side.
void writeTopViewPng(const std::string& path, const mapping::SurfelMap& map, const Trajectory& trajectory,
                     int max_side = 1200);

}  // namespace suma::pipeline
