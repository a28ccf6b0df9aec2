// Moving vehicles: positions as a function of time and seed, and ray casting against their boxes.
#include "suma/sim/vehicles.hpp"

#include <cmath>
#include <limits>

#include "suma/core/errors.hpp"

namespace suma::sim {

MovingVehicles::MovingVehicles(const CityOptions& city, int count) : ground_(city.ground) {
  if (count < 0)
    throw ConfigError("the number of moving vehicles must not be negative, got " + std::to_string(count));
  lo_[0] = city.area[0];
  lo_[1] = city.area[1];
  hi_[0] = city.area[2];
  hi_[1] = city.area[3];
  const double p = city.pitch();
  // Street centre lines inside the area, per axis of travel: driving along x uses the lines y = k p.
  std::vector<double> lines[2];
  for (int axis = 0; axis < 2; ++axis) {
    const int other = 1 - axis;
    for (double k = std::ceil(lo_[other] / p); k * p <= hi_[other]; k += 1.0) lines[axis].push_back(k * p);
  }
  if (count > 0 && lines[0].empty() && lines[1].empty())
    throw ConfigError("moving vehicles: no street in the city area");
  std::uint64_t h = mixHash(city.seed ^ 0x7EC1A5B0F00D5EEDull);
  auto uni = [&h]() {
    h = mixHash(h);
    return hashUniform(h);
  };
  const double lane = city.street_m / 4.0;
  for (int i = 0; i < count; ++i) {
    Vehicle v;
    v.axis = uni() < 0.5 ? 0 : 1;
    if (lines[v.axis].empty()) v.axis = 1 - v.axis;
    const auto& ls = lines[v.axis];
    const double line =
        ls[std::min(ls.size() - 1, static_cast<std::size_t>(uni() * static_cast<double>(ls.size())))];
    v.dir = uni() < 0.5 ? 1.0 : -1.0;
    // Right-hand traffic: along +x the right is -y; along +y it is +x.
    v.cross = line + (v.axis == 0 ? -v.dir : v.dir) * lane;
    v.speed = 3.0 + 4.0 * uni();
    v.s0 = lo_[v.axis] + uni() * (hi_[v.axis] - lo_[v.axis]);
    v.length = 4.2 + 0.8 * uni();
    v.height = 1.45 + 0.25 * uni();
    v.reflectance = static_cast<float>(0.15 + 0.6 * uni());
    vehicles_.push_back(v);
  }
}

SceneBox MovingVehicles::boxAt(std::size_t i, double t_s) const {
  const Vehicle& v = vehicles_.at(i);
  const double len = hi_[v.axis] - lo_[v.axis];
  double s = std::fmod(v.s0 - lo_[v.axis] + v.dir * v.speed * t_s, len);
  if (s < 0.0) s += len;
  s += lo_[v.axis];
  Eigen::Vector2d c;
  c[v.axis] = s;
  c[1 - v.axis] = v.cross;
  const double g = ground_(c.x(), c.y());
  Eigen::Vector2d half;
  half[v.axis] = 0.5 * v.length;
  half[1 - v.axis] = 0.5 * v.width;
  SceneBox b;
  b.min = Eigen::Vector3d(c.x() - half.x(), c.y() - half.y(), g + 0.25);
  b.max = Eigen::Vector3d(c.x() + half.x(), c.y() + half.y(), g + v.height);
  b.material = Material::Car;
  b.reflectance = v.reflectance;
  return b;
}

std::vector<SceneBox> MovingVehicles::boxesAt(double t_s) const {
  std::vector<SceneBox> out;
  out.reserve(vehicles_.size());
  for (std::size_t i = 0; i < vehicles_.size(); ++i) out.push_back(boxAt(i, t_s));
  return out;
}

std::optional<SceneHit> castBoxes(const std::vector<SceneBox>& boxes, const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& d, double max_t) {
  std::optional<SceneHit> best;
  double best_t = max_t;
  for (std::size_t id = 0; id < boxes.size(); ++id) {
    const SceneBox& b = boxes[id];
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    int axis = -1;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        miss = o[k] < b.min[k] || o[k] > b.max[k];
        continue;
      }
      double a = (b.min[k] - o[k]) / d[k], c = (b.max[k] - o[k]) / d[k];
      if (a > c) std::swap(a, c);
      if (a > t0) {
        t0 = a;
        axis = k;
      }
      t1 = std::min(t1, c);
      miss = t0 > t1;
    }
    if (miss || axis < 0 || t0 <= 1e-6 || t0 >= best_t) continue;
    best_t = t0;
    SceneHit h;
    h.t = t0;
    h.normal = Eigen::Vector3d::Zero();
    h.normal[axis] = d[axis] > 0 ? -1.0 : 1.0;
    h.material = b.material;
    h.reflectance = b.reflectance;
    h.primitive = static_cast<std::uint32_t>(id);
    best = h;
  }
  return best;
}

}  // namespace suma::sim
