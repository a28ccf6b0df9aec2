#pragma once
// Exact ray casting against analytic primitives, for scans with known geometry.
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"

namespace suma::sim {

struct Plane {
  Eigen::Vector3d normal;  ///< unit
  double offset;           ///< points x with normal . x == offset
};

/// Axis-aligned box, seen from inside or outside.
struct Box {
  Eigen::Vector3d min, max;
};

struct Hit {
  double t;                ///< distance along the unit ray
  Eigen::Vector3d normal;  ///< unit surface normal facing the ray origin
};

class AnalyticScene {
 public:
  void add(const Plane& p) { planes_.push_back(p); }
  void add(const Box& b) { boxes_.push_back(b); }

  /// Nearest hit along origin + t * dir (dir unit), t in (0, max_t].
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_t) const;

  /// One ray through the centre of every pixel of `g` from the sensor at T_world_sensor; returns the
  /// hits (range <= max_t) in the sensor frame, in row-major pixel order. `normals`, when given,
  /// receives the true surface normal (sensor frame) of each point.
  Scan renderPixelCentres(const SensorGeometry& g, const Eigen::Isometry3d& T_world_sensor, double max_t,
                          std::vector<Eigen::Vector3f>* normals = nullptr) const;

  /// A 60 x 24 m courtyard of 10 m walls around the origin with a box (a parked van) in it:
  /// every return of a KITTI-like sensor at 1.7 m height hits a plane.
  static AnalyticScene courtyard();

 private:
  std::vector<Plane> planes_;
  std::vector<Box> boxes_;
};

/// Direction (sensor frame) of the ray through the centre of pixel (u, v) of `g`.
Eigen::Vector3d pixelCentreRay(const SensorGeometry& g, int u, int v);

}  // namespace suma::sim
