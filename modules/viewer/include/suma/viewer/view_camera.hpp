#pragma once
// The orbit camera of the offscreen picture and the window: a point looked at, a distance, an
// azimuth and elevation (degrees) and a vertical field of view, z up, the convention of MRPT's
// CCamera. The eye and the pinhole projection are computed here too, so a test can project known
// points exactly as the renderer does.
#include <vector>

#include <Eigen/Core>

namespace suma::viewer {

struct ViewCamera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double distance_m = 50.0;
  double azimuth_deg = -60.0;
  double elevation_deg = 35.0;
  double fov_deg = 45.0;  ///< vertical

  Eigen::Vector3d eye() const;
  /// Pixel (column, row from the top-left corner) of world point `p` in a width x height image;
  /// false when the point is behind the camera.
  bool project(const Eigen::Vector3d& p, int width, int height, Eigen::Vector2d& pixel) const;
};

/// A camera that sees all of `points` (the trajectory) plus `margin_m` around them, at the given
/// azimuth / elevation, for an image of aspect width / height.
ViewCamera fitCamera(const std::vector<Eigen::Vector3d>& points, double aspect, double margin_m = 15.0,
                     double azimuth_deg = -60.0, double elevation_deg = 35.0, double fov_deg = 45.0);

}  // namespace suma::viewer
