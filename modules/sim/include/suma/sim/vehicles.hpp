#pragma once
// Moving vehicles for the simulator: car-sized boxes driving along the city's streets, each a pure
// function of time and the seed. They are cast against next to the static scene (not in its grid).
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "suma/sim/city.hpp"
#include "suma/sim/scene.hpp"

namespace suma::sim {

class MovingVehicles {
 public:
  /// `count` vehicles on the street centre lines (multiples of city.pitch()) inside city.area, each
  /// in the right-hand lane (street_m / 4 off the centre line) of one street, straight through the
  /// junctions, at 3-7 m/s, wrapping round at the area's edge; on city.ground. Seeded by city.seed.
  MovingVehicles(const CityOptions& city, int count);

  std::size_t size() const { return vehicles_.size(); }
  /// Vehicle i at time t (seconds): an axis-aligned box (4.2-5 m x 1.8 m, 0.25 to 1.45-1.7 m
  /// above the ground under its centre), Material::Car.
  SceneBox boxAt(std::size_t i, double t_s) const;
  std::vector<SceneBox> boxesAt(double t_s) const;
  /// Speed of vehicle i, m/s.
  double speed(std::size_t i) const { return vehicles_[i].speed; }

 private:
  struct Vehicle {
    int axis = 0;        ///< 0: drives along x, 1: along y
    double cross = 0.0;  ///< the lane's other coordinate
    double dir = 1.0;    ///< +1 / -1 along the axis
    double speed = 5.0;  ///< m/s
    double s0 = 0.0;     ///< position along the axis at t = 0
    double length = 4.5, width = 1.8, height = 1.5;
    float reflectance = 0.4f;
  };
  std::vector<Vehicle> vehicles_;
  double lo_[2] = {0, 0}, hi_[2] = {0, 0};
  GroundHeight ground_;
};

/// Nearest hit of origin + t dir (dir unit), t in (1e-6, max_t), among `boxes` (opaque; a box holding
/// the origin is not hit).
std::optional<SceneHit> castBoxes(const std::vector<SceneBox>& boxes, const Eigen::Vector3d& origin,
                                  const Eigen::Vector3d& dir, double max_t);

}  // namespace suma::sim
