// LiDAR presets and the per-beam scan simulation (rows split over threads).
#include "suma/sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "suma/core/errors.hpp"

namespace suma::sim {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<double> linear(double top, double bottom, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = top + (bottom - top) * i / (n - 1);
  return v;
}

}  // namespace

std::vector<std::string> LidarModel::presetNames() { return {"kitti_hdl64", "vlp16", "os1_64", "os1_128"}; }

LidarModel LidarModel::preset(const std::string& name) {
  LidarModel m;
  m.name = name;
  if (name == "kitti_hdl64") {
    // HDL-64E S2: two blocks of 32 lasers, approximated as evenly spaced (docs/simulator.md).
    m.elevations_deg = linear(2.0, -8.33, 32);
    const auto lower = linear(-8.83, -24.8, 32);
    m.elevations_deg.insert(m.elevations_deg.end(), lower.begin(), lower.end());
    m.columns = 2083;  // 0.1728 deg: the 10 Hz resolution, ~120k points per KITTI scan
    m.max_range_m = 120.0;
  } else if (name == "vlp16") {
    m.elevations_deg = linear(15.0, -15.0, 16);
    m.columns = 1800;  // 0.2 deg at 10 Hz
    m.max_range_m = 100.0;
  } else if (name == "os1_64") {
    m.elevations_deg = linear(16.6, -16.6, 64);
    m.columns = 1024;
    m.max_range_m = 120.0;
  } else if (name == "os1_128") {
    m.elevations_deg = linear(22.5, -22.5, 128);
    m.columns = 1024;
    m.max_range_m = 120.0;
  } else {
    std::string list;
    for (const auto& n : presetNames()) list += (list.empty() ? "" : ", ") + n;
    throw ConfigError("unknown simulated sensor '" + name + "' (known: " + list + ")");
  }
  return m;
}

Eigen::Vector3d beamDirection(const LidarModel& m, int row, int col) {
  const double el = m.elevations_deg[static_cast<std::size_t>(row)] * kDeg;
  const double az = (180.0 - (col + 0.5) * m.azimuthStepDeg()) * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

Scan simulateScan(const Scene& scene, const LidarModel& m, const Eigen::Isometry3d& T, const ScanOptions& o) {
  const int rows = static_cast<int>(m.elevations_deg.size());
  if (rows == 0 || m.columns <= 0) throw ConfigError("lidar model '" + m.name + "' has no beams");
  std::vector<std::vector<Point>> per_row(static_cast<std::size_t>(rows));
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d origin = T.translation();
  const std::uint64_t scan_key = mixHash(o.seed * 0x100000001B3ull ^ mixHash(o.scan_index));

  auto run_row = [&](int r) {
    std::mt19937_64 rng(mixHash(scan_key ^ static_cast<std::uint64_t>(r)));
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    auto& out = per_row[static_cast<std::size_t>(r)];
    out.reserve(static_cast<std::size_t>(m.columns));
    for (int c = 0; c < m.columns; ++c) {
      const Eigen::Vector3d d_s = beamDirection(m, r, c);
      const Eigen::Vector3d d_w = R * d_s;
      const std::uint64_t key = mixHash(scan_key + static_cast<std::uint64_t>(r) * 1000003ull + static_cast<std::uint64_t>(c));
      // Draw both numbers for every ray, so one ray's outcome never shifts another's noise.
      const double n = noise(rng);
      const double drop = uni(rng);
      const double jitter = uni(rng);
      const auto hit = scene.cast(origin, d_w, m.max_range_m, key);
      if (!hit || drop < m.dropout) continue;
      const double range = hit->t + m.range_noise_m * n;
      if (range < m.min_range_m || range > m.max_range_m) continue;
      const double cos_inc = std::abs(hit->normal.dot(d_w));
      const double intensity = std::clamp(hit->reflectance * (0.4 + 0.6 * cos_inc) + 0.03 * (jitter - 0.5), 0.0, 1.0);
      const Eigen::Vector3d p = range * d_s;
      out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                     static_cast<float>(intensity)});
    }
  };
  const int threads = std::clamp(o.threads, 1, 64);
  if (threads == 1) {
    for (int r = 0; r < rows; ++r) run_row(r);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (int r = t; r < rows; r += threads) run_row(r);
      });
    }
    for (auto& th : pool) th.join();
  }
  Scan scan;
  std::size_t total = 0;
  for (const auto& v : per_row) total += v.size();
  scan.points.reserve(total);
  for (const auto& v : per_row) scan.points.insert(scan.points.end(), v.begin(), v.end());
  return scan;
}

}  // namespace suma::sim
