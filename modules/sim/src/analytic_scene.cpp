#include "suma/sim/analytic_scene.hpp"

#include <cmath>
#include <limits>

#include "suma/core/units.hpp"

namespace suma::sim {

namespace {

std::optional<Hit> castPlane(const Plane& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double denom = p.normal.dot(d);
  if (std::abs(denom) < 1e-12) return std::nullopt;
  const double t = (p.offset - p.normal.dot(o)) / denom;
  if (!(t > 0.0)) return std::nullopt;
  return Hit{t, denom < 0.0 ? p.normal : Eigen::Vector3d(-p.normal)};
}

// Slab test; returns the first surface crossed (entry from outside, exit from inside).
std::optional<Hit> castBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis_near = -1, axis_far = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return std::nullopt;
      continue;
    }
    double t0 = (b.min[a] - o[a]) / d[a];
    double t1 = (b.max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      axis_near = a;
    }
    if (t1 < t_far) {
      t_far = t1;
      axis_far = a;
    }
  }
  if (t_near > t_far || t_far <= 0.0) return std::nullopt;
  const bool inside = t_near <= 0.0;
  const double t = inside ? t_far : t_near;
  const int axis = inside ? axis_far : axis_near;
  if (axis < 0) return std::nullopt;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = d[axis] > 0.0 ? -1.0 : 1.0;  // facing the ray origin
  return Hit{t, n};
}

}  // namespace

std::optional<Hit> AnalyticScene::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                       double max_t) const {
  std::optional<Hit> best;
  auto consider = [&](const std::optional<Hit>& h) {
    if (h && h->t <= max_t && (!best || h->t < best->t)) best = h;
  };
  for (const Plane& p : planes_) consider(castPlane(p, origin, dir));
  for (const Box& b : boxes_) consider(castBox(b, origin, dir));
  return best;
}

Eigen::Vector3d pixelCentreRay(const SensorGeometry& g, int u, int v) {
  const double elevation = deg2rad(g.fov_up_deg - (v + 0.5) * g.fovDeg() / g.height);
  const double yaw = M_PI * (1.0 - 2.0 * (u + 0.5) / g.width);
  return {std::cos(elevation) * std::cos(yaw), std::cos(elevation) * std::sin(yaw), std::sin(elevation)};
}

Scan AnalyticScene::renderPixelCentres(const SensorGeometry& g, const Eigen::Isometry3d& T_world_sensor,
                                       double max_t, std::vector<Eigen::Vector3f>* normals) const {
  Scan scan;
  if (normals) normals->clear();
  const Eigen::Vector3d origin = T_world_sensor.translation();
  const Eigen::Matrix3d R = T_world_sensor.rotation();
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      const Eigen::Vector3d d_s = pixelCentreRay(g, u, v);
      const auto hit = cast(origin, R * d_s, max_t);
      if (!hit) continue;
      const Eigen::Vector3d p = d_s * hit->t;
      scan.points.push_back(
          {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 0.5f});
      if (normals) normals->push_back((R.transpose() * hit->normal).cast<float>());
    }
  }
  return scan;
}

AnalyticScene AnalyticScene::courtyard() {
  AnalyticScene s;
  s.add(Plane{Eigen::Vector3d::UnitZ(), 0.0});                             // ground
  s.add(Box{Eigen::Vector3d(-30, -12, -1), Eigen::Vector3d(30, 12, 10)});  // walls (seen from inside)
  s.add(Box{Eigen::Vector3d(6, 3, 0), Eigen::Vector3d(11, 5, 2.5)});       // a van
  return s;
}

}  // namespace suma::sim
