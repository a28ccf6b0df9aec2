// LiDAR presets and the per-beam scan simulation (rows split over threads).
#include "suma/sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "suma/core/errors.hpp"
#include "suma/core/units.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::sim {

namespace {

std::vector<double> linear(double top, double bottom, int n) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = top + (bottom - top) * i / (n - 1);
  return v;
}

}  // namespace

// The 64 beam elevations of KITTI's HDL-64E, top first (rings in file order), in degrees. Measured
// from the real scans, not from a calibration file: every scan of KITTI raw 2011_09_26 drives 0048
// (22 scans) and 0052 (78 scans) whose points split into 64 rings at the azimuth seam straight ahead
// (99 of 100), each ring fitted as z = h tan(elevation) + offset over its points with horizontal
// range h >= 4 m (least squares, then again without residuals over 0.1 m), the median over the 99
// scans; `suma sim --estimate-elevations DRIVE,...` prints it (docs/simulator.md). Spread over the
// scans: under 0.004 deg for rings 0-42, up to 0.035 deg for 43-62 and 0.15 deg for ring 63 (few
// far points). The fitted offsets (laser heights above the origin: 0.209-0.198 m for the upper
// block, 0.126-0.116 m for the lower) are not simulated.
const std::vector<double> kKittiHdl64ElevationsDeg = {
    1.937,   1.574,   1.305,   0.872,   0.579,   0.181,   -0.089,  -0.452,   //
    -0.803,  -1.201,  -1.494,  -1.833,  -2.208,  -2.547,  -2.874,  -3.236,   //
    -3.539,  -3.936,  -4.216,  -4.588,  -4.914,  -5.251,  -5.611,  -5.958,   //
    -6.329,  -6.676,  -6.999,  -7.287,  -7.679,  -8.058,  -8.310,  -8.711,   //
    -9.026,  -9.574,  -10.062, -10.471, -10.957, -11.599, -12.115, -12.562,  //
    -13.041, -13.485, -14.048, -14.598, -15.189, -15.657, -16.177, -16.554,  //
    -17.187, -17.731, -18.324, -18.797, -19.320, -19.736, -20.222, -20.787,  //
    -21.313, -21.934, -22.438, -22.857, -23.323, -23.971, -24.509, -25.002,
};

std::vector<std::string> LidarModel::presetNames() { return {"kitti_hdl64", "vlp16", "os1_64", "os1_128"}; }

LidarModel LidarModel::preset(const std::string& name) {
  LidarModel m;
  m.name = name;
  if (name == "kitti_hdl64") {
    m.elevations_deg = kKittiHdl64ElevationsDeg;
    m.columns = 2083;  // 0.1728 deg: the 10 Hz resolution, ~120k points per KITTI scan
    m.max_range_m = 120.0;
    m.elevation_bias_deg = io::kKittiVerticalCorrectionDeg;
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

void drawUnitErrors(LidarModel& m, const UnitErrorSizes& sizes, std::uint64_t seed) {
  std::mt19937_64 rng(mixHash(seed ^ 0x5eed0fca11b7a7e5ull));
  std::normal_distribution<double> g(0.0, 1.0);
  const std::size_t beams = m.elevations_deg.size();
  m.elevation_error_deg.assign(beams, 0.0);
  m.azimuth_error_deg.assign(beams, 0.0);
  m.range_offset_m.assign(beams, 0.0);
  // Three draws per beam in a fixed order, so one size never changes another's draws.
  for (std::size_t b = 0; b < beams; ++b) {
    m.elevation_error_deg[b] = sizes.elevation_deg * g(rng);
    m.azimuth_error_deg[b] = sizes.azimuth_deg * g(rng);
    m.range_offset_m[b] = sizes.range_offset_m * g(rng);
  }
}

namespace {

/// The unit vector at elevation `el` and azimuth `az` (radians; sensor frame).
Eigen::Vector3d direction(double el, double az) {
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

/// Column `col`'s azimuth (radians): column 0 backwards, then clockwise.
double columnAzimuth(const LidarModel& m, int col) {
  return deg2rad(180.0 - (col + 0.5) * m.azimuthStepDeg());
}

}  // namespace

Eigen::Vector3d beamDirection(const LidarModel& m, int row, int col) {
  return direction(deg2rad(m.elevations_deg[static_cast<std::size_t>(row)]), columnAzimuth(m, col));
}

double columnSweepFraction(const LidarModel& m, int col) {
  // Clockwise angle from straight ahead of the column's azimuth 180 - (col + 0.5) step.
  double cw = std::fmod((col + 0.5) * m.azimuthStepDeg() - 180.0, 360.0);
  if (cw < 0.0) cw += 360.0;
  return cw / 360.0;
}

Scan simulateScan(const Scene& scene, const LidarModel& m, const Eigen::Isometry3d& T, const ScanOptions& o) {
  const int rows = static_cast<int>(m.elevations_deg.size());
  if (rows == 0 || m.columns <= 0) throw ConfigError("lidar model '" + m.name + "' has no beams");
  std::vector<std::vector<Point>> per_row(static_cast<std::size_t>(rows));
  std::vector<std::vector<float>> per_row_time(static_cast<std::size_t>(rows));
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d origin = T.translation();
  const std::uint64_t scan_key = mixHash(o.seed * 0x100000001B3ull ^ mixHash(o.scan_index));
  const bool distort = o.sweep_end.has_value();
  const auto cols = static_cast<std::size_t>(m.columns);
  // Per column: the pose of the moment (motion distortion) and the vehicles within reach then.
  std::vector<Eigen::Matrix3d> col_R;
  std::vector<Eigen::Vector3d> col_origin;
  std::vector<float> col_time;
  if (distort) {
    col_R.resize(cols);
    col_origin.resize(cols);
    col_time.resize(cols);
    const Eigen::Quaterniond q0(R), q1(o.sweep_end->linear());
    const Eigen::Vector3d o1 = o.sweep_end->translation();
    for (std::size_t c = 0; c < cols; ++c) {
      const double f = columnSweepFraction(m, static_cast<int>(c));
      col_R[c] = q0.slerp(f, q1).toRotationMatrix();
      col_origin[c] = (1.0 - f) * origin + f * o1;
      col_time[c] = static_cast<float>(f * o.sweep_period_s);
    }
  }
  const bool vehicles = o.vehicles != nullptr && o.vehicles->size() > 0;
  std::vector<std::vector<SceneBox>> col_boxes;
  if (vehicles) {
    col_boxes.resize(distort ? cols : 1);
    for (std::size_t c = 0; c < col_boxes.size(); ++c) {
      const double t = o.time_s + (distort ? static_cast<double>(col_time[c]) : 0.0);
      const Eigen::Vector3d& from = distort ? col_origin[c] : origin;
      for (std::size_t i = 0; i < o.vehicles->size(); ++i) {
        SceneBox b = o.vehicles->boxAt(i, t);
        if ((0.5 * (b.min + b.max) - from).norm() < m.max_range_m + 4.0) col_boxes[c].push_back(b);
      }
    }
  }

  auto beam_error = [&](const std::vector<double>& v, int r) {
    return v.empty() ? 0.0 : v[static_cast<std::size_t>(r)];
  };
  auto run_row = [&](int r) {
    // The unit's residuals: the beam is cast where it really points, its point placed where the
    // calibration (the table) says it points.
    const double el_true = deg2rad(m.elevations_deg[static_cast<std::size_t>(r)] + m.elevation_bias_deg +
                                   beam_error(m.elevation_error_deg, r));
    const double az_error = deg2rad(beam_error(m.azimuth_error_deg, r));
    const double range_offset = beam_error(m.range_offset_m, r);
    const bool miscalibrated =
        m.elevation_bias_deg != 0.0 || !m.elevation_error_deg.empty() || !m.azimuth_error_deg.empty();
    std::mt19937_64 rng(mixHash(scan_key ^ static_cast<std::uint64_t>(r)));
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    auto& out = per_row[static_cast<std::size_t>(r)];
    auto& out_time = per_row_time[static_cast<std::size_t>(r)];
    out.reserve(static_cast<std::size_t>(m.columns));
    if (distort) out_time.reserve(static_cast<std::size_t>(m.columns));
    for (int c = 0; c < m.columns; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      const Eigen::Vector3d d_s = beamDirection(m, r, c);
      const Eigen::Vector3d d_cast = miscalibrated ? direction(el_true, columnAzimuth(m, c) + az_error) : d_s;
      const Eigen::Vector3d& from = distort ? col_origin[cu] : origin;
      const Eigen::Vector3d d_w = distort ? Eigen::Vector3d(col_R[cu] * d_cast) : Eigen::Vector3d(R * d_cast);
      const std::uint64_t key =
          mixHash(scan_key + static_cast<std::uint64_t>(r) * 1000003ull + static_cast<std::uint64_t>(c));
      // Draw both numbers for every ray, so one ray's outcome never shifts another's noise.
      const double n = noise(rng);
      const double drop = uni(rng);
      const double jitter = uni(rng);
      auto hit = scene.cast(from, d_w, m.max_range_m, key);
      if (vehicles) {
        const auto& boxes = col_boxes[distort ? cu : 0];
        if (!boxes.empty()) {
          if (auto v = castBoxes(boxes, from, d_w, hit ? hit->t : m.max_range_m)) hit = v;
        }
      }
      if (!hit || drop < m.dropout) continue;
      const double range = hit->t + range_offset + (m.range_noise_m + m.range_noise_per_m * hit->t) * n;
      if (range < m.min_range_m || range > m.max_range_m) continue;
      const double cos_inc = std::abs(hit->normal.dot(d_w));
      const double intensity =
          std::clamp(hit->reflectance * (0.4 + 0.6 * cos_inc) + 0.03 * (jitter - 0.5), 0.0, 1.0);
      const Eigen::Vector3d p = range * d_s;
      out.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                     static_cast<float>(intensity)});
      if (distort) out_time.push_back(col_time[cu]);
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
  if (distort) {
    scan.time_offset_s.reserve(total);
    for (const auto& v : per_row_time)
      scan.time_offset_s.insert(scan.time_offset_s.end(), v.begin(), v.end());
  }
  return scan;
}

}  // namespace suma::sim
