// Built-in routes (rounded street polygons) and KITTI pose-file routes.
#include "suma/sim/routes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_map>

#include "suma/core/errors.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::sim {

namespace {

/// The xy cell of a point on a grid of `cell` metres, and one key for a hash map of such cells.
long cellIndex(double v, double cell) { return static_cast<long>(std::floor(v / cell)); }
long long cellKey(long x, long y) { return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffll); }

/// A line or a circular arc of the rounded polygon.
struct Piece {
  bool arc = false;
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero(),
                  dir = Eigen::Vector2d::UnitX();    ///< line: start, unit direction
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< arc
  double radius = 0.0, angle0 = 0.0, sweep = 0.0;    ///< arc: signed sweep (left turn > 0)
  double length = 0.0;

  void at(double s, Eigen::Vector2d& p, double& heading) const {
    if (!arc) {
      p = p0 + s * dir;
      heading = std::atan2(dir.y(), dir.x());
      return;
    }
    const double sign = sweep > 0 ? 1.0 : -1.0;
    const double a = angle0 + sign * s / radius;
    p = centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    heading = a + sign * 0.5 * 3.14159265358979323846;
  }
};

std::vector<Piece> roundPolygon(const std::vector<Eigen::Vector2d>& P, double R) {
  const std::size_t n = P.size();
  if (n < 3) throw ConfigError("a route polygon needs at least 3 corners");
  struct Corner {
    Eigen::Vector2d in, out;
    Piece arc;
    bool turns;
  };
  std::vector<Corner> corners(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = (P[i] - P[(i + n - 1) % n]).normalized();
    const Eigen::Vector2d b = (P[(i + 1) % n] - P[i]).normalized();
    const double cross = a.x() * b.y() - a.y() * b.x();
    const double theta = std::atan2(cross, a.dot(b));
    Corner& c = corners[i];
    c.turns = std::abs(theta) > 1e-9;
    if (!c.turns) {
      c.in = c.out = P[i];
      continue;
    }
    if (std::abs(theta) > 3.0) throw ConfigError("a route polygon must not reverse at a corner");
    const double d = R * std::tan(0.5 * std::abs(theta));
    c.in = P[i] - d * a;
    c.out = P[i] + d * b;
    const Eigen::Vector2d left(-a.y(), a.x());
    c.arc.arc = true;
    c.arc.radius = R;
    c.arc.centre = c.in + (theta > 0 ? R : -R) * left;
    const Eigen::Vector2d r0 = c.in - c.arc.centre;
    c.arc.angle0 = std::atan2(r0.y(), r0.x());
    c.arc.sweep = theta;
    c.arc.length = R * std::abs(theta);
  }
  std::vector<Piece> pieces;
  for (std::size_t i = 0; i < n; ++i) {
    const Corner& c = corners[i];
    if (c.turns) pieces.push_back(c.arc);
    const Eigen::Vector2d end = corners[(i + 1) % n].in;
    Piece line;
    line.p0 = c.out;
    line.length = (end - c.out).norm();
    if (line.length < 0.0 || (end - c.out).dot(P[(i + 1) % n] - P[i]) < -1e-9) {
      throw ConfigError("route corners too close for the corner radius");
    }
    line.dir = (P[(i + 1) % n] - P[i]).normalized();
    if (line.length > 1e-9) pieces.push_back(line);
  }
  return pieces;
}

}  // namespace

std::vector<std::string> builtinRouteNames() { return {"block", "eight", "revisit", "ladder"}; }

std::vector<Eigen::Vector2d> builtinWaypoints(const std::string& name, double pitch) {
  std::vector<std::pair<int, int>> g;
  if (name == "block") {
    g = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  } else if (name == "eight") {
    g = {{1, 1}, {0, 1}, {0, 0}, {1, 0}, {1, 1}, {1, 2}, {2, 2}, {2, 1}};
  } else if (name == "revisit") {
    g = {{0, 0}, {3, 0}, {3, 2}, {0, 2}, {0, 0}, {2, 0}, {2, 2}, {1, 2}, {1, 0}, {3, 0}, {3, 1}, {0, 1}};
  } else if (name == "ladder") {
    g = {{0, 0}, {4, 0}, {4, 1}, {0, 1}};
  } else {
    throw ConfigError("unknown route '" + name +
                      "' (built-in: block, eight, revisit, ladder; or a KITTI pose file .txt)");
  }
  std::vector<Eigen::Vector2d> out;
  for (const auto& [x, y] : g) out.emplace_back(x * pitch, y * pitch);
  return out;
}

Trajectory sampleRoute(const std::vector<Eigen::Vector2d>& polygon, const GroundHeight& ground,
                       const RouteOptions& o) {
  if (!(o.speed_mps > 0.0 && o.speed_mps <= 40.0)) throw ConfigError("route speed must be in (0, 40] m/s");
  const auto pieces = roundPolygon(polygon, o.corner_radius_m);
  double total = 0.0;
  for (const auto& p : pieces) total += p.length;
  const double step = o.speed_mps * kScanPeriodS;
  const std::size_t n = o.scans > 0 ? o.scans : static_cast<std::size_t>(std::floor(total / step));
  Trajectory out;
  out.reserve(n);
  std::size_t k = 0;
  double k_start = 0.0;  // arc length where piece k starts
  for (std::size_t i = 0; i < n; ++i) {
    double s = std::fmod(static_cast<double>(i) * step, total);
    if (s < k_start) {  // next lap
      k = 0;
      k_start = 0.0;
    }
    while (s > k_start + pieces[k].length && k + 1 < pieces.size()) k_start += pieces[k++].length;
    Eigen::Vector2d p;
    double heading;
    pieces[k].at(s - k_start, p, heading);
    const Eigen::Vector2d f(std::cos(heading), std::sin(heading)), l(-f.y(), f.x());
    // Slopes over a 2 m wheelbase-like baseline.
    const double slope_f = (ground((p + f).x(), (p + f).y()) - ground((p - f).x(), (p - f).y())) / 2.0;
    const double slope_l = (ground((p + l).x(), (p + l).y()) - ground((p - l).x(), (p - l).y())) / 2.0;
    StampedPose sp;
    sp.timestamp_s = static_cast<double>(i) * kScanPeriodS;
    sp.T_world_sensor.linear() = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(-std::atan(slope_f), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(std::atan(slope_l), Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    sp.T_world_sensor.translation() = Eigen::Vector3d(p.x(), p.y(), ground(p.x(), p.y()) + o.sensor_height_m);
    out.push_back(sp);
  }
  return out;
}

Eigen::Isometry3d simTrVeloToCam0() {
  Eigen::Matrix3d R;
  R << 0, -1, 0,  //
      0, 0, -1,   //
      1, 0, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(-0.01198, -0.05404, -0.29220);
  return T;
}

Trajectory kittiFileRoute(const std::string& path, std::size_t scans) {
  const Trajectory cam = io::readKittiPoses(path);
  if (scans > cam.size()) {
    throw ConfigError(path + " has " + std::to_string(cam.size()) + " poses; asked for " +
                      std::to_string(scans) + " scans");
  }
  const std::size_t n = scans == 0 ? cam.size() : scans;
  const Eigen::Isometry3d Tr = simTrVeloToCam0();
  const Eigen::Isometry3d Tr_inv = Tr.inverse();
  Trajectory out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back({static_cast<double>(i) * kScanPeriodS, Tr_inv * cam[i].T_world_sensor * Tr});
  }
  return out;
}

double reconcileRevisitHeights(Trajectory& route, double sigma_m, double min_track_gap_m) {
  if (!(sigma_m > 0.0)) throw ConfigError("reconcileRevisitHeights: sigma must be positive");
  const std::size_t n = route.size();
  const double cell = 3.0 * sigma_m;
  std::vector<double> along(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    along[i] =
        along[i - 1] +
        (route[i].T_world_sensor.translation() - route[i - 1].T_world_sensor.translation()).head<2>().norm();
  }
  std::unordered_map<long long, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d t = route[i].T_world_sensor.translation();
    cells[cellKey(cellIndex(t.x(), cell), cellIndex(t.y(), cell))].push_back(i);
  }
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = route[i].T_world_sensor.translation().z();
  const double r2 = cell * cell, inv2s2 = 1.0 / (2.0 * sigma_m * sigma_m);
  double largest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d t = route[i].T_world_sensor.translation();
    const long cx = cellIndex(t.x(), cell), cy = cellIndex(t.y(), cell);
    double wsum = 0.0, dzsum = 0.0;  // the other passes' pull, so a single pass stays bit for bit
    for (long a = cx - 1; a <= cx + 1; ++a)
      for (long b = cy - 1; b <= cy + 1; ++b) {
        const auto it = cells.find(cellKey(a, b));
        if (it == cells.end()) continue;
        for (const std::size_t j : it->second) {
          const double d2 = (route[j].T_world_sensor.translation() - t).head<2>().squaredNorm();
          if (d2 > r2) continue;
          const double w = std::exp(-d2 * inv2s2);
          wsum += w;
          if (std::abs(along[j] - along[i]) > min_track_gap_m) dzsum += w * (z[j] - z[i]);
        }
      }
    const double zi = z[i] + dzsum / wsum;  // wsum >= 1: the pose itself
    largest = std::max(largest, std::abs(zi - z[i]));
    route[i].T_world_sensor.translation().z() = zi;
  }
  return largest;
}

GroundHeight groundUnderRoute(const Trajectory& route, double sensor_height_m) {
  if (route.empty()) throw ConfigError("groundUnderRoute: empty route");
  constexpr double kCell = 10.0;
  using Cells = std::unordered_map<long long, std::vector<Eigen::Vector3d>>;
  auto cells = std::make_shared<Cells>();
  for (const auto& p : route) {
    const Eigen::Vector3d t = p.T_world_sensor.translation();
    (*cells)[cellKey(cellIndex(t.x(), kCell), cellIndex(t.y(), kCell))].push_back(t);
  }
  const Eigen::Vector3d fallback = route.front().T_world_sensor.translation();
  return [cells, fallback, sensor_height_m](double x, double y) {
    const long cx = cellIndex(x, kCell), cy = cellIndex(y, kCell);
    double best = std::numeric_limits<double>::infinity(), z = fallback.z();
    for (long ring = 0; ring < 14; ++ring) {
      for (long i = cx - ring; i <= cx + ring; ++i)
        for (long j = cy - ring; j <= cy + ring; ++j) {
          if (std::max(std::abs(i - cx), std::abs(j - cy)) != ring) continue;
          auto it = cells->find(cellKey(i, j));
          if (it == cells->end()) continue;
          for (const auto& t : it->second) {
            const double d = (t.x() - x) * (t.x() - x) + (t.y() - y) * (t.y() - y);
            if (d < best) best = d, z = t.z();
          }
        }
      // Every point of a ring r cell is at least (r - 1) cells away: stop once that exceeds the best.
      if (std::isfinite(best) && (ring * kCell) * (ring * kCell) > best) break;
    }
    return z - sensor_height_m;
  };
}

}  // namespace suma::sim
