#pragma once
// Parameters of frame-to-model odometry (paper step 3), defaults from the method's reference values.
#include <cstdint>

namespace suma::odometry {

struct OdometryConfig {
  std::uint32_t max_iterations = 10;
  double convergence = 1e-4;            ///< stop when |delta t| + |delta w| falls below this
  double max_distance_m = 2.0;          ///< reject pairs farther apart
  double max_normal_angle_deg = 30.0;   ///< reject pairs whose normals differ more
  double huber_k = 0.5;                 ///< Huber threshold, metres
  double fallback_translation_m = 0.4;  ///< result this far from the prediction: try frame-to-frame
  double fallback_rotation_rad = 0.1;
  double min_inlier_ratio = 0.1;  ///< fewer inliers / valid data pixels: tracking lost
  /// Fewer inliers / valid data pixels than this: a weak frame-to-model alignment, checked against
  /// frame-to-frame as a jump is (decision 119; tracking keeps 0.29 or more on the real drives).
  double weak_inlier_ratio = 0.25;
  double degenerate_ratio = 1e-4;  ///< smallest / largest eigenvalue of J^T W J below: degenerate
  /// Motion-compensate each sweep with the last motion estimate (constant velocity) before
  /// projection (decision 113). Off: points as given. On: by each point's time where the scan has
  /// them (raw sweeps from a driver, pcap or rawlog), else by its azimuth (the sweep starts facing
  /// forward at the scan's time, turning clockwise). Auto: on for scans with per-point times, off for
  /// scans without (KITTI's files, which are already compensated).
  enum class Deskew { Off, On, Auto };
  Deskew deskew = Deskew::Auto;
};

}  // namespace suma::odometry
