// Uniform grid over boxes and triangles; Amanatides-Woo 3D DDA traversal.
#include "suma/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "suma/core/errors.hpp"

namespace suma::sim {

namespace {

constexpr double kEps = 1e-6;

struct Aabb {
  Eigen::Vector3d lo, hi;
};

Aabb boundsOf(const SceneTriangle& t) {
  return {t.a.cwiseMin(t.b).cwiseMin(t.c), t.a.cwiseMax(t.b).cwiseMax(t.c)};
}

/// Slab test: entry and exit distances of the ray through the box, or false when it misses.
bool slab(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o,
          const Eigen::Vector3d& inv, double& t0, double& t1, int& axis) {
  t0 = -std::numeric_limits<double>::infinity();
  t1 = std::numeric_limits<double>::infinity();
  axis = 0;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv[k];
    double b = (hi[k] - o[k]) * inv[k];
    if (std::isnan(a) || std::isnan(b)) {  // ray parallel to the slab, origin on its plane
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      axis = k;
    }
    t1 = std::min(t1, b);
  }
  return t0 <= t1;
}

}  // namespace

std::uint64_t mixHash(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double hashUniform(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

void Scene::build(double cell_m) {
  if (!(cell_m > 0.0)) throw ConfigError("scene grid cell size must be positive");
  if (size() == 0) throw ConfigError("scene is empty: nothing to index");
  cell_ = cell_m;
  lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  hi_ = -lo_;
  std::vector<Aabb> bounds;
  bounds.reserve(size());
  for (const auto& b : boxes_) bounds.push_back({b.min, b.max});
  for (const auto& t : triangles_) bounds.push_back(boundsOf(t));
  for (const auto& a : bounds) {
    lo_ = lo_.cwiseMin(a.lo);
    hi_ = hi_.cwiseMax(a.hi);
  }
  lo_ -= Eigen::Vector3d::Constant(1e-3);
  hi_ += Eigen::Vector3d::Constant(1e-3);
  for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>(std::ceil((hi_[k] - lo_[k]) / cell_)));
  const std::size_t n_cells = static_cast<std::size_t>(dims_[0]) * static_cast<std::size_t>(dims_[1]) *
                              static_cast<std::size_t>(dims_[2]);
  auto range = [&](const Aabb& a, Eigen::Vector3i& c0, Eigen::Vector3i& c1) {
    for (int k = 0; k < 3; ++k) {
      c0[k] = std::clamp(static_cast<int>(std::floor((a.lo[k] - lo_[k]) / cell_)), 0, dims_[k] - 1);
      c1[k] = std::clamp(static_cast<int>(std::floor((a.hi[k] - lo_[k]) / cell_)), 0, dims_[k] - 1);
    }
  };
  auto index = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(x);
  };
  std::vector<std::uint32_t> counts(n_cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < bounds.size(); ++i) {
      Eigen::Vector3i c0, c1;
      range(bounds[i], c0, c1);
      for (int z = c0.z(); z <= c1.z(); ++z)
        for (int y = c0.y(); y <= c1.y(); ++y)
          for (int x = c0.x(); x <= c1.x(); ++x) {
            const std::size_t c = index(x, y, z);
            if (pass == 0) {
              ++counts[c + 1];
            } else {
              items_[counts[c]++] = static_cast<std::uint32_t>(i);
            }
          }
    }
    if (pass == 0) {
      for (std::size_t c = 0; c < n_cells; ++c) counts[c + 1] += counts[c];
      cell_start_ = counts;
      items_.assign(counts[n_cells], 0);
    }
  }
}

void Scene::test(std::uint32_t id, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 const Eigen::Vector3d& inv, std::uint64_t ray_key, SceneHit& best, bool& found) const {
  if (id < boxes_.size()) {
    const SceneBox& b = boxes_[id];
    double t0, t1;
    int axis;
    if (!slab(b.min, b.max, o, inv, t0, t1, axis) || t0 <= kEps) return;
    double t = t0;
    if (b.density < 1.0f) {
      const std::uint64_t h = mixHash(ray_key ^ mixHash(id + 0x51ED270Bull));
      if (hashUniform(h) >= b.density) return;
      t = t0 + 0.5 * hashUniform(mixHash(h)) * std::min(t1 - t0, 1.0);  // foliage: somewhere inside
    }
    if (t >= best.t) return;
    best.t = t;
    best.normal = Eigen::Vector3d::Zero();
    best.normal[axis] = d[axis] > 0 ? -1.0 : 1.0;
    best.material = b.material;
    best.reflectance = b.reflectance;
    best.primitive = id;
    found = true;
    return;
  }
  const SceneTriangle& tri = triangles_[id - boxes_.size()];
  // Moeller-Trumbore.
  const Eigen::Vector3d e1 = tri.b - tri.a, e2 = tri.c - tri.a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-12) return;
  const double inv_det = 1.0 / det;
  const Eigen::Vector3d s = o - tri.a;
  const double u = s.dot(p) * inv_det;
  if (u < 0.0 || u > 1.0) return;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv_det;
  if (v < 0.0 || u + v > 1.0) return;
  const double t = e2.dot(q) * inv_det;
  if (t <= kEps || t >= best.t) return;
  Eigen::Vector3d n = e1.cross(e2).normalized();
  if (n.dot(d) > 0) n = -n;
  best.t = t;
  best.normal = n;
  best.material = tri.material;
  best.reflectance = tri.reflectance;
  best.primitive = id;
  found = true;
}

std::optional<SceneHit> Scene::castBruteForce(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                              double max_t, std::uint64_t ray_key) const {
  const Eigen::Vector3d inv = dir.cwiseInverse();
  SceneHit best;
  best.t = max_t;
  bool found = false;
  for (std::uint32_t i = 0; i < size(); ++i) test(i, origin, dir, inv, ray_key, best, found);
  if (!found) return std::nullopt;
  return best;
}

std::optional<SceneHit> Scene::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_t,
                                    std::uint64_t ray_key) const {
  if (cell_start_.empty()) throw ConfigError("Scene::cast before Scene::build");
  const Eigen::Vector3d inv = dir.cwiseInverse();
  double t_in, t_out;
  int axis;
  if (!slab(lo_, hi_, origin, inv, t_in, t_out, axis)) return std::nullopt;
  t_in = std::max(t_in, 0.0);
  t_out = std::min(t_out, max_t);
  if (t_in > t_out) return std::nullopt;
  const Eigen::Vector3d start = origin + t_in * dir;
  Eigen::Vector3i c, step;
  Eigen::Vector3d t_max, t_delta;
  for (int k = 0; k < 3; ++k) {
    c[k] = std::clamp(static_cast<int>(std::floor((start[k] - lo_[k]) / cell_)), 0, dims_[k] - 1);
    if (dir[k] > 0) {
      step[k] = 1;
      t_max[k] = (lo_[k] + (c[k] + 1) * cell_ - origin[k]) * inv[k];
      t_delta[k] = cell_ * inv[k];
    } else if (dir[k] < 0) {
      step[k] = -1;
      t_max[k] = (lo_[k] + c[k] * cell_ - origin[k]) * inv[k];
      t_delta[k] = -cell_ * inv[k];
    } else {
      step[k] = 0;
      t_max[k] = std::numeric_limits<double>::infinity();
      t_delta[k] = std::numeric_limits<double>::infinity();
    }
  }
  SceneHit best;
  best.t = max_t;
  bool found = false;
  while (true) {
    const std::size_t cell = (static_cast<std::size_t>(c.z()) * static_cast<std::size_t>(dims_[1]) +
                              static_cast<std::size_t>(c.y())) *
                                 static_cast<std::size_t>(dims_[0]) +
                             static_cast<std::size_t>(c.x());
    for (std::uint32_t j = cell_start_[cell]; j < cell_start_[cell + 1]; ++j) {
      test(items_[j], origin, dir, inv, ray_key, best, found);
    }
    int k = 0;
    if (t_max[1] < t_max[k]) k = 1;
    if (t_max[2] < t_max[k]) k = 2;
    const double cell_exit = t_max[k];
    if (found && best.t <= cell_exit) break;  // nothing in a later cell can be nearer
    if (cell_exit > t_out) break;
    c[k] += step[k];
    if (c[k] < 0 || c[k] >= dims_[k]) break;
    t_max[k] += t_delta[k];
  }
  if (!found) return std::nullopt;
  return best;
}

}  // namespace suma::sim
