#pragma once
// A procedural city: a street grid with junctions, blocks with sidewalks and kerbs, buildings at
// varying setbacks with recessed doors and balconies, poles and signs, parked cars, trees and hedges
// (porous), on sloped, uneven ground (a triangle mesh). Deterministic for a given seed.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "suma/sim/scene.hpp"

namespace suma::sim {

/// Ground height (m) at (x, y).
using GroundHeight = std::function<double(double, double)>;

/// The built-in ground: a 1 % slope along x, 0.5 % along y, 0.4 m swells (60 m) and 5 cm bumps.
double defaultGround(double x, double y);

struct CityOptions {
  std::uint64_t seed = 1;
  double block_m = 60.0;   ///< block edge, kerb to kerb (at least 30 m)
  double street_m = 14.0;  ///< road width between the kerbs
  /// Area to fill (x0, y0, x1, y1); blocks are placed on the grid of pitch block_m + street_m whose
  /// street centre lines pass through multiples of the pitch.
  Eigen::Vector4d area{-150.0, -150.0, 370.0, 300.0};
  double ground_cell_m = 2.0;
  GroundHeight ground = defaultGround;
  /// Optional corridor: every non-ground primitive whose footprint comes within `clearance_m` of one
  /// of these xy points is left out (routes that do not follow the streets, e.g. KITTI poses).
  std::vector<Eigen::Vector2d> corridor;
  double clearance_m = 6.0;
  /// Every block gets the same buildings, furniture and cars (a city built to alias: loop-closure
  /// tests must not take one street for another).
  bool identical_blocks = false;

  double pitch() const { return block_m + street_m; }
};

/// Generates the city; the scene is built (indexed) and ready to cast.
Scene generateCity(const CityOptions& options);

}  // namespace suma::sim
