#pragma once
// A ray-castable scene of axis-aligned boxes and triangles under a uniform 3D grid (3D DDA
// traversal). Boxes may be porous (trees, hedges): a ray then hits them with probability `density`,
// decided by a hash of (ray key, primitive), at a jittered depth inside the box. Porosity is a pure
// function of the ray key, so the grid and the brute-force reference give identical answers.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace suma::sim {

enum class Material : std::uint8_t { Ground, Sidewalk, Kerb, Facade, Balcony, Pole, Sign, Car, Vegetation };

struct SceneBox {
  Eigen::Vector3d min, max;
  Material material = Material::Facade;
  float reflectance = 0.3f;  ///< 0..1, scaled by the incidence angle for the intensity
  float density = 1.0f;      ///< < 1: porous; probability that a ray entering the box returns
};

struct SceneTriangle {
  Eigen::Vector3d a, b, c;
  Material material = Material::Ground;
  float reflectance = 0.2f;
};

struct SceneHit {
  double t = 0.0;                                     ///< distance along the unit ray
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, facing the ray origin
  Material material = Material::Ground;
  float reflectance = 0.0f;
  std::uint32_t primitive = 0;  ///< index: boxes first, then triangles
};

class Scene {
 public:
  void add(const SceneBox& b) { boxes_.push_back(b); }
  void add(const SceneTriangle& t) { triangles_.push_back(t); }
  const std::vector<SceneBox>& boxes() const { return boxes_; }
  const std::vector<SceneTriangle>& triangles() const { return triangles_; }
  std::size_t size() const { return boxes_.size() + triangles_.size(); }

  /// Builds the uniform grid (cells of `cell_m`); call after the last add() and before cast().
  void build(double cell_m = 2.0);

  /// Nearest hit along origin + t dir (dir unit), t in (1e-6, max_t]; `ray_key` seeds porosity.
  std::optional<SceneHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_t,
                               std::uint64_t ray_key) const;
  /// The same by testing every primitive (reference for tests).
  std::optional<SceneHit> castBruteForce(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                         double max_t, std::uint64_t ray_key) const;

  Eigen::Vector3d boundsMin() const { return lo_; }
  Eigen::Vector3d boundsMax() const { return hi_; }

 private:
  /// Tests primitive `id` and improves `best` (its t is the current limit).
  void test(std::uint32_t id, const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& inv,
            std::uint64_t ray_key, SceneHit& best, bool& found) const;

  std::vector<SceneBox> boxes_;
  std::vector<SceneTriangle> triangles_;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();
  double cell_ = 2.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> cell_start_;  ///< CSR: primitives of cell c are items_[start[c] .. start[c+1])
  std::vector<std::uint32_t> items_;
};

/// splitmix64: the counter-based hash behind per-ray randomness.
std::uint64_t mixHash(std::uint64_t x);
/// A uniform double in [0, 1) from a hash.
double hashUniform(std::uint64_t h);

}  // namespace suma::sim
