#pragma once
// Do a scan's points fit a sensor geometry? A VLP-16 scan read with the HDL-64E preset lands on ten
// of the image's 64 rows, every other row empty, and gives no normals and no surfels: silent
// nonsense, unless it is caught before the run (issue 18).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"

namespace suma {

struct SensorFit {
  std::size_t in_range = 0;  ///< points within [min_range_m, max_range_m]
  std::size_t in_fov = 0;    ///< of those, inside the vertical field of view
  int rows_spanned = 0;      ///< image rows between the lowest and the highest point in the view
  int rows_hit = 0;          ///< of those, rows that at least one point falls on
};

/// Projects the points' elevations onto the image rows of `g` (the preprocessing's row formula).
SensorFit measureSensorFit(const std::vector<Point>& points, const SensorGeometry& g);

/// Why the points do not fit `g`: most of them outside its vertical field of view, or most image rows
/// between the lowest and the highest point empty (a sensor with fewer beams than rows). nullopt
/// when they fit, or when fewer than `min_points` are in range (too few to tell).
std::optional<std::string> sensorMisfit(const SensorFit& fit, const SensorGeometry& g,
                                        std::size_t min_points = 1000);

}  // namespace suma
