#pragma once
// Rotating LiDAR models with their beam elevation tables, and the scan simulator.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/sim/scene.hpp"

namespace suma::sim {

struct LidarModel {
  std::string name;
  std::vector<double> elevations_deg;  ///< one per beam, top first
  int columns = 2083;                  ///< azimuth steps per revolution
  double min_range_m = 0.9;
  double max_range_m = 120.0;
  double range_noise_m = 0.02;  ///< 1-sigma Gaussian range noise
  double dropout = 0.01;        ///< probability that a return is lost

  double azimuthStepDeg() const { return 360.0 / columns; }

  /// kitti_hdl64, vlp16, os1_64, os1_128; else ConfigError listing them.
  static LidarModel preset(const std::string& name);
  static std::vector<std::string> presetNames();
};

/// Direction (sensor frame: x forward, y left, z up) of beam `row` at column `col`. Column 0 looks
/// backwards (azimuth +180 deg); columns turn clockwise seen from above.
Eigen::Vector3d beamDirection(const LidarModel& m, int row, int col);

struct ScanOptions {
  std::uint64_t seed = 1;
  std::uint64_t scan_index = 0;  ///< with the seed, decides the noise of this scan
  int threads = 2;
};

/// One sweep from T_world_sensor (no motion during the sweep). Points in the sensor frame, ordered by
/// beam (top first), then by column, like KITTI's .bin files; intensity in 0..1 from the surface
/// reflectance and the incidence angle. Deterministic for (seed, scan_index) whatever `threads`.
Scan simulateScan(const Scene& scene, const LidarModel& model, const Eigen::Isometry3d& T_world_sensor,
                  const ScanOptions& options);

}  // namespace suma::sim
