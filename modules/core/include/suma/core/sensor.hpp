#pragma once
// The spherical image geometry of a rotating scanner (paper step 2).
#include <string>
#include <vector>

namespace suma {

/// KITTI's HDL-64E places its points this much below where they are (degrees of elevation, every
/// beam; decision 116): the KITTI reader raises them by it (io::kKittiVerticalCorrectionDeg), and
/// the kitti_hdl64 image, the paper's +3 .. -25 deg, is raised with them (decision 118).
inline constexpr double kKittiHdl64ElevationCorrectionDeg = 0.205;

/// W x H spherical image: column 0 looks backwards (yaw = +pi), columns advance clockwise seen from
/// above; row 0 is the top edge (fov_up). Ranges outside [min_range_m, max_range_m] are dropped.
struct SensorGeometry {
  std::string name = "kitti_hdl64";
  int width = 900;
  int height = 64;
  double fov_up_deg = 3.0 + kKittiHdl64ElevationCorrectionDeg;  // the paper's +3 .. -25 deg, raised
  double fov_down_deg = -25.0 + kKittiHdl64ElevationCorrectionDeg;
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
