// Procedural city generation: blocks on a street grid, each side lined with lots.
#include "suma/sim/city.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include "suma/core/errors.hpp"

namespace suma::sim {

namespace {

constexpr double kSidewalk = 3.0;  ///< kerb to property line
constexpr double kFoot = 1.5;      ///< primitives reach this far below the ground

/// xy points bucketed in 10 m cells, for "is this footprint near the route" queries.
class Corridor {
 public:
  Corridor(const std::vector<Eigen::Vector2d>& pts, double clearance) : clearance_(clearance) {
    for (const auto& p : pts) cells_[key(cellOf(p.x()), cellOf(p.y()))].push_back(p);
  }
  bool empty() const { return cells_.empty(); }
  bool near(double x0, double y0, double x1, double y1) const {
    for (long cx = cellOf(x0 - clearance_); cx <= cellOf(x1 + clearance_); ++cx)
      for (long cy = cellOf(y0 - clearance_); cy <= cellOf(y1 + clearance_); ++cy) {
        auto it = cells_.find(key(cx, cy));
        if (it == cells_.end()) continue;
        for (const auto& p : it->second) {
          const double dx = std::max({x0 - p.x(), 0.0, p.x() - x1});
          const double dy = std::max({y0 - p.y(), 0.0, p.y() - y1});
          if (dx * dx + dy * dy < clearance_ * clearance_) return true;
        }
      }
    return false;
  }

 private:
  static long cellOf(double v) { return static_cast<long>(std::floor(v / 10.0)); }
  static long long key(long x, long y) { return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffll); }
  double clearance_;
  std::unordered_map<long long, std::vector<Eigen::Vector2d>> cells_;
};

/// One side of a block: u runs along the kerb, v inwards from it.
struct Side {
  Eigen::Vector2d origin, u_dir, in_dir;
  double length;
};

class Builder {
 public:
  Builder(const CityOptions& o, Scene& scene)
      : o_(o), scene_(scene), rng_(o.seed), corridor_(o.corridor, o.clearance_m) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return uni(0.0, 1.0) < p; }

  double groundAt(const Side& s, double u, double v) const {
    const Eigen::Vector2d p = s.origin + u * s.u_dir + v * s.in_dir;
    return o_.ground(p.x(), p.y());
  }

  /// A box in side-local coordinates; z absolute.
  void box(const Side& s, double u0, double u1, double v0, double v1, double z0, double z1, Material m,
           float refl, float density = 1.0f) {
    const Eigen::Vector2d a = s.origin + u0 * s.u_dir + v0 * s.in_dir;
    const Eigen::Vector2d b = s.origin + u1 * s.u_dir + v1 * s.in_dir;
    SceneBox bx;
    bx.min = Eigen::Vector3d(std::min(a.x(), b.x()), std::min(a.y(), b.y()), z0);
    bx.max = Eigen::Vector3d(std::max(a.x(), b.x()), std::max(a.y(), b.y()), z1);
    if (!corridor_.empty() && corridor_.near(bx.min.x(), bx.min.y(), bx.max.x(), bx.max.y())) return;
    bx.material = m;
    bx.reflectance = refl;
    bx.density = density;
    scene_.add(bx);
  }

  void block(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  void ground();

 private:
  void building(const Side& s, double u0, double u1);
  void streetFurniture(const Side& s);

  const CityOptions& o_;
  Scene& scene_;
  std::mt19937_64 rng_;
  Corridor corridor_;
};

void Builder::block(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  if (o_.identical_blocks) rng_.seed(o_.seed);  // the same draws, so the same block, every time
  const double L = hi.x() - lo.x();
  const Side sides[4] = {{lo, {1, 0}, {0, 1}, L},
                         {{lo.x(), hi.y()}, {1, 0}, {0, -1}, L},
                         {lo, {0, 1}, {1, 0}, hi.y() - lo.y()},
                         {{hi.x(), lo.y()}, {0, 1}, {-1, 0}, hi.y() - lo.y()}};
  for (int k = 0; k < 4; ++k) {
    const Side& s = sides[k];
    // Sidewalk slabs and kerb stones in 6 m pieces, each level with the ground at its centre.
    for (double u = 0.0; u < s.length - 1e-9; u += 6.0) {
      const double u1 = std::min(u + 6.0, s.length);
      const double g = groundAt(s, 0.5 * (u + u1), 1.5);
      box(s, u, u1, 0.15, kSidewalk, g - kFoot, g + 0.12, Material::Sidewalk, 0.3f);
      box(s, u, u1, 0.0, 0.15, g - kFoot, g + 0.14, Material::Kerb, 0.4f);
    }
    // Lots: the x-running sides take the corners; the others stop short of them.
    const double margin = k < 2 ? 0.0 : 24.0;
    double u = margin;
    while (u < s.length - margin - 4.0) {
      const double w = std::min(uni(8.0, 20.0), s.length - margin - u);
      if (chance(0.85)) {
        building(s, u, u + w);
      } else if (chance(0.6)) {  // an open lot behind a hedge
        const double g = groundAt(s, u + 0.5 * w, kSidewalk + 1.0);
        box(s, u + 0.5, u + w - 0.5, kSidewalk + 0.3, kSidewalk + 1.1, g - kFoot, g + uni(0.9, 1.6),
            Material::Vegetation, 0.3f, 0.8f);
      }
      u += w;
    }
    streetFurniture(s);
  }
}

void Builder::building(const Side& s, double u0, double u1) {
  const double setback = chance(0.7) ? 0.0 : uni(1.0, 4.0);
  const double vf = kSidewalk + setback;  // facade line
  const double depth = uni(10.0, 18.0);
  const double height = uni(7.0, 28.0);
  const float refl = static_cast<float>(uni(0.15, 0.6));
  const double g = std::min(
      {groundAt(s, u0, vf), groundAt(s, u1, vf), groundAt(s, u0, vf + depth), groundAt(s, u1, vf + depth)});
  const double gf = groundAt(s, 0.5 * (u0 + u1), vf);  // street-level reference of this facade
  const double top = gf + height;
  box(s, u0, u1, vf + 0.4, vf + depth, g - kFoot, top, Material::Facade,
      refl);  // body behind the front layer
  // The front layer (0.4 m) with a recessed bay over the full height and recessed doors below.
  std::vector<std::pair<double, double>> gaps;
  if (u1 - u0 > 10.0 && chance(0.4)) {
    const double c = uni(u0 + 3.0, u1 - 5.0);
    gaps.push_back({c, c + uni(2.0, 3.5)});
  }
  const double upper = gf + 2.4;
  auto layer = [&](double z0, double z1, const std::vector<std::pair<double, double>>& holes) {
    double a = u0;
    for (const auto& [h0, h1] : holes) {
      if (h0 > a) box(s, a, h0, vf, vf + 0.4, z0, z1, Material::Facade, refl);
      a = std::max(a, h1);
    }
    if (a < u1) box(s, a, u1, vf, vf + 0.4, z0, z1, Material::Facade, refl);
  };
  layer(upper, top, gaps);
  auto lower = gaps;
  const int doors = 1 + (u1 - u0 > 14.0 ? 1 : 0);
  for (int d = 0; d < doors; ++d) {
    const double c = uni(u0 + 1.0, u1 - 2.2);
    lower.push_back({c, c + 1.2});
  }
  std::sort(lower.begin(), lower.end());
  layer(g - kFoot, upper, lower);
  if (setback > 1.5 && chance(0.6)) {  // front garden hedge
    box(s, u0 + 0.5, u1 - 0.5, kSidewalk + 0.2, kSidewalk + 1.0, gf - kFoot, gf + uni(0.8, 1.5),
        Material::Vegetation, 0.3f, 0.8f);
  }
  if (chance(0.45) && height > 9.0) {  // balconies on every floor above the ground floor
    for (double z = gf + 3.0; z < top - 2.0; z += 3.0) {
      for (double u = u0 + 1.0; u + 3.0 < u1 - 0.5; u += 5.0) {
        box(s, u, u + 3.0, vf - 1.2, vf, z, z + 0.15, Material::Balcony, 0.35f);
        box(s, u, u + 3.0, vf - 1.2, vf - 1.1, z + 0.15, z + 1.0, Material::Balcony, 0.5f);
      }
    }
  }
}

void Builder::streetFurniture(const Side& s) {
  for (double u = uni(3.0, 10.0); u < s.length - 2.0; u += uni(12.0, 25.0)) {  // poles, some with signs
    const double g = groundAt(s, u, 0.5);
    const double h = uni(3.5, 7.0);
    box(s, u, u + 0.12, 0.4, 0.52, g - kFoot, g + h, Material::Pole, 0.45f);
    if (chance(0.5)) box(s, u - 0.24, u + 0.36, 0.3, 0.35, g + h - 1.2, g + h - 0.6, Material::Sign, 0.9f);
  }
  for (double u = uni(2.0, 8.0); u < s.length - 2.0; u += uni(8.0, 16.0)) {  // trees
    if (!chance(0.5)) continue;
    const double g = groundAt(s, u, 1.6);
    const double r = uni(1.5, 2.5);
    box(s, u - 0.15, u + 0.15, 1.45, 1.75, g - kFoot, g + 2.6, Material::Vegetation, 0.25f);
    box(s, u - r, u + r, 1.6 - r, 1.6 + r, g + 2.5, g + 2.5 + uni(2.5, 5.0), Material::Vegetation, 0.25f,
        static_cast<float>(uni(0.35, 0.65)));
  }
  for (double u = 8.0; u + 4.4 < s.length - 8.0; u += uni(5.2, 7.0)) {  // parked cars, off the junctions
    if (!chance(0.45)) continue;
    const double g = groundAt(s, u + 2.2, -1.2);
    const float refl = static_cast<float>(uni(0.1, 0.8));
    box(s, u, u + 4.4, -2.1, -0.3, g + 0.25, g + 1.0, Material::Car, refl);
    box(s, u + 0.9, u + 3.5, -1.95, -0.45, g + 1.0, g + uni(1.4, 1.7), Material::Car, refl);
  }
}

void Builder::ground() {
  const double c = o_.ground_cell_m;
  const auto& a = o_.area;
  const int nx = static_cast<int>(std::ceil((a[2] - a[0]) / c));
  const int ny = static_cast<int>(std::ceil((a[3] - a[1]) / c));
  std::vector<double> h((static_cast<std::size_t>(nx) + 1) * (static_cast<std::size_t>(ny) + 1));
  auto at = [&](int i, int j) -> double& {
    return h[static_cast<std::size_t>(j) * (static_cast<std::size_t>(nx) + 1) + static_cast<std::size_t>(i)];
  };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) at(i, j) = o_.ground(a[0] + i * c, a[1] + j * c);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector3d p00(a[0] + i * c, a[1] + j * c, at(i, j));
      const Eigen::Vector3d p10(a[0] + (i + 1) * c, a[1] + j * c, at(i + 1, j));
      const Eigen::Vector3d p01(a[0] + i * c, a[1] + (j + 1) * c, at(i, j + 1));
      const Eigen::Vector3d p11(a[0] + (i + 1) * c, a[1] + (j + 1) * c, at(i + 1, j + 1));
      const float refl = static_cast<float>(
          0.12 + 0.16 * hashUniform(mixHash(o_.seed ^ (static_cast<std::uint64_t>(j) << 32 |
                                                       static_cast<std::uint32_t>(i)))));
      scene_.add(SceneTriangle{p00, p10, p11, Material::Ground, refl});
      scene_.add(SceneTriangle{p00, p11, p01, Material::Ground, refl});
    }
}

}  // namespace

double defaultGround(double x, double y) {
  return 0.01 * x + 0.005 * y +
         0.4 * std::sin(x / 60.0 * 6.283185307179586) * std::cos(y / 75.0 * 6.283185307179586) +
         0.05 * std::sin(x * 0.7 + 1.3) * std::sin(y * 0.9 + 0.4);
}

Scene generateCity(const CityOptions& o) {
  if (!(o.block_m >= 30.0) || !(o.street_m >= 6.0)) {
    throw ConfigError("city: block_m must be >= 30 m and street_m >= 6 m");
  }
  if (!(o.area[2] > o.area[0]) || !(o.area[3] > o.area[1])) throw ConfigError("city: empty area");
  Scene scene;
  Builder b(o, scene);
  const double p = o.pitch();
  for (long i = static_cast<long>(std::ceil(o.area[0] / p)); (i + 1) * p <= o.area[2]; ++i)
    for (long j = static_cast<long>(std::ceil(o.area[1] / p)); (j + 1) * p <= o.area[3]; ++j) {
      b.block({i * p + 0.5 * o.street_m, j * p + 0.5 * o.street_m},
              {(i + 1) * p - 0.5 * o.street_m, (j + 1) * p - 0.5 * o.street_m});
    }
  b.ground();
  scene.build(2.0);
  return scene;
}

}  // namespace suma::sim
