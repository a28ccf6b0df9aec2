#pragma once
#include <cstdint>
#include <vector>

namespace suma {

/// One LiDAR return in the sensor frame. 16 bytes, the layout of KITTI .bin files and of the GPU's
/// vec4 point buffers.
struct Point {
  float x, y, z;
  float intensity;
};
static_assert(sizeof(Point) == 16);

/// One sweep of a rotating scanner.
struct Scan {
  double timestamp_s = 0.0;   ///< time of the sweep, seconds (dataset clock; Unix time where known)
  std::vector<Point> points;  ///< sensor frame, metres
  /// Per-point time after timestamp_s in seconds (for deskewing); empty when the source has none,
  /// else one value per point.
  std::vector<float> time_offset_s;
};

}  // namespace suma
