#include "suma/viewer/view_camera.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace suma::viewer {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

Eigen::Vector3d ViewCamera::eye() const {
  const double az = azimuth_deg * kDegToRad, el = elevation_deg * kDegToRad;
  return target +
         distance_m * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

bool ViewCamera::project(const Eigen::Vector3d& p, int width, int height, Eigen::Vector2d& pixel) const {
  // gluLookAt with z up, then gluPerspective: what MRPT's viewport does with this camera.
  const Eigen::Vector3d e = eye();
  const Eigen::Vector3d f = (target - e).normalized();
  const Eigen::Vector3d s = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d u = s.cross(f);
  const Eigen::Vector3d d = p - e;
  const double depth = f.dot(d);
  if (depth <= 1e-9) return false;
  const double fy = 1.0 / std::tan(0.5 * fov_deg * kDegToRad);
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  const double ndc_x = fy / aspect * s.dot(d) / depth;
  const double ndc_y = fy * u.dot(d) / depth;
  pixel = Eigen::Vector2d(0.5 * (ndc_x + 1.0) * width, 0.5 * (1.0 - ndc_y) * height);
  return true;
}

ViewCamera fitCamera(const std::vector<Eigen::Vector3d>& points, double aspect, double margin_m,
                     double azimuth_deg, double elevation_deg, double fov_deg) {
  ViewCamera c;
  c.azimuth_deg = azimuth_deg;
  c.elevation_deg = elevation_deg;
  c.fov_deg = fov_deg;
  if (points.empty()) return c;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= margin_m;
  hi.array() += margin_m;
  c.target = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  const double half_v = 0.5 * fov_deg * kDegToRad;
  const double half_h = std::atan(std::tan(half_v) * aspect);
  c.distance_m = radius / std::sin(std::min(half_v, half_h));
  return c;
}

}  // namespace suma::viewer
