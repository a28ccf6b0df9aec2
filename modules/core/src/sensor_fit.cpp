#include "suma/core/sensor_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "suma/core/units.hpp"

namespace suma {

SensorFit measureSensorFit(const std::vector<Point>& points, const SensorGeometry& g) {
  SensorFit fit;
  const double up = deg2rad(g.fov_up_deg), fov = deg2rad(g.fovDeg());
  std::vector<char> hit(static_cast<std::size_t>(g.height), 0);
  int lowest = g.height, highest = -1;
  for (const Point& p : points) {
    const double r = std::sqrt(double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z);
    if (!(r >= g.min_range_m && r <= g.max_range_m)) continue;
    ++fit.in_range;
    const double v = (up - std::asin(p.z / r)) / fov * g.height;
    if (!(v >= 0.0 && v < g.height)) continue;
    ++fit.in_fov;
    const int row = static_cast<int>(v);
    hit[static_cast<std::size_t>(row)] = 1;
    lowest = std::min(lowest, row);
    highest = std::max(highest, row);
  }
  if (highest >= lowest) {
    fit.rows_spanned = highest - lowest + 1;
    fit.rows_hit = static_cast<int>(std::count(hit.begin(), hit.end(), 1));
  }
  return fit;
}

std::optional<std::string> sensorMisfit(const SensorFit& fit, const SensorGeometry& g,
                                        std::size_t min_points) {
  if (fit.in_range < min_points) return std::nullopt;
  char buf[400];
  if (2 * fit.in_fov < fit.in_range) {
    std::snprintf(buf, sizeof buf,
                  "%zu of %zu points in range lie outside the vertical field of view of sensor '%s' (%.1f to "
                  "%.1f deg)",
                  fit.in_range - fit.in_fov, fit.in_range, g.name.c_str(), g.fov_down_deg, g.fov_up_deg);
    return std::string(buf);
  }
  if (2 * fit.rows_hit < fit.rows_spanned) {
    std::snprintf(buf, sizeof buf,
                  "the points fall on %d of the %d image rows of sensor '%s' (%d rows over %.1f to %.1f deg) "
                  "that they span: the scanner has fewer beams than the preset has rows",
                  fit.rows_hit, fit.rows_spanned, g.name.c_str(), g.height, g.fov_down_deg, g.fov_up_deg);
    return std::string(buf);
  }
  return std::nullopt;
}

}  // namespace suma
