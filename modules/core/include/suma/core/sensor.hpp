#pragma once
// The spherical image geometry of a rotating scanner (paper step 2).
#include <string>
#include <vector>

namespace suma {

/// W x H spherical image: column 0 looks backwards (yaw = +pi), columns advance clockwise seen from
/// above; row 0 is the top edge (fov_up). Ranges outside [min_range_m, max_range_m] are dropped.
struct SensorGeometry {
  std::string name = "kitti_hdl64";
  int width = 900;
  int height = 64;
  double fov_up_deg = 3.2;  // the paper's +3 .. -25 deg raised with KITTI's corrected beams
  double fov_down_deg = -24.8;
  double min_range_m = 2.0;
  double max_range_m = 75.0;

  double fovDeg() const { return fov_up_deg - fov_down_deg; }
  /// Angular size of a pixel (the larger of the two axes), radians; used for surfel radii.
  double pixelAngleRad() const;
  /// Throws ConfigError naming the offending field when the geometry is unusable.
  void validate() const;

  /// A named preset: kitti_hdl64, vlp16, vlp32c, os1_64, os1_128. Throws ConfigError otherwise.
  static SensorGeometry preset(const std::string& name);
  static std::vector<std::string> presetNames();
};

}  // namespace suma
