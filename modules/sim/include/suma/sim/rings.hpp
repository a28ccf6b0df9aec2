#pragma once
// Rings of a rotating-LiDAR scan stored ring by ring (KITTI .bin files, the simulator's scans), and
// the per-ring elevation estimate behind the kitti_hdl64 table (docs/simulator.md).
#include <cstddef>
#include <vector>

#include "suma/core/scan.hpp"

namespace suma::sim {

/// Points [begin, end) of one ring.
struct RingRange {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

/// Splits a scan whose points are stored ring after ring, each ring one turn of azimuth that starts
/// and ends at `seam_deg` (atan2(y, x) in degrees: 0 for KITTI's files, whose rings start and end
/// straight ahead; 180 for the simulator's, which start behind). The turning direction is read from
/// the data. A ring ends where the azimuth measured from the seam wraps around; pieces spanning less
/// than 90 deg of azimuth (a ring overshooting the seam by a few points) are dropped.
std::vector<RingRange> splitRings(const Scan& scan, double seam_deg);

struct RingElevation {
  double elevation_deg = 0.0;  ///< the beam's elevation: atan of the slope of z over horizontal range
  double offset_m = 0.0;       ///< z at zero horizontal range: the laser's height above the sensor origin
  std::size_t points = 0;      ///< points used (after the outlier pass)
};

/// Least-squares line z = h tan(elevation) + offset through the ring's points with horizontal range
/// h >= min_range_m, then once more without the points more than 0.1 m off the first line. A
/// laser mounted `offset` above the origin sees atan2(z, h) = elevation + atan(offset / h): the
/// fit separates the two where the median of atan2(z, h) would mix them. Fewer than 50 points: an
/// estimate with points = 0.
RingElevation fitRingElevation(const Scan& scan, const RingRange& ring, double min_range_m = 4.0);

}  // namespace suma::sim
