#pragma once
// Rotating LiDAR models with their beam elevation tables, and the scan simulator.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/sim/scene.hpp"
#include "suma/sim/vehicles.hpp"

namespace suma::sim {

struct LidarModel {
  std::string name;
  std::vector<double> elevations_deg;  ///< one per beam, top first
  int columns = 2083;                  ///< azimuth steps per revolution
  double min_range_m = 0.9;
  double max_range_m = 120.0;
  double range_noise_m = 0.02;     ///< 1-sigma Gaussian range noise
  double dropout = 0.01;           ///< probability that a return is lost
  double range_noise_per_m = 0.0;  ///< 1-sigma range noise added per metre of range
  /// One unit's calibration residuals, one per beam (empty: none): the beam is cast at the table's
  /// elevation plus elevation_error_deg and the azimuth plus azimuth_error_deg, and its range reads
  /// range_offset_m long, while the point is placed along the table's direction (as the sensor's
  /// calibration file, which is the table, places it). unitErrors() draws them.
  std::vector<double> elevation_error_deg;
  std::vector<double> azimuth_error_deg;
  std::vector<double> range_offset_m;
  /// The unit's common elevation error: every beam is cast this much higher than the table, its
  /// point placed on the table. kitti_hdl64: io::kKittiVerticalCorrectionDeg, as KITTI's data (what
  /// suma's KITTI readers correct by default, decision 116); the other presets 0.
  double elevation_bias_deg = 0.0;

  double azimuthStepDeg() const { return 360.0 / columns; }

  /// kitti_hdl64, vlp16, os1_64, os1_128; else ConfigError listing them.
  static LidarModel preset(const std::string& name);
  static std::vector<std::string> presetNames();
};

/// The 1-sigma sizes of a unit's calibration residuals (docs/simulator.md, "Sensor errors").
struct UnitErrorSizes {
  double elevation_deg = 0.0;
  double azimuth_deg = 0.0;
  double range_offset_m = 0.0;
};

/// Draws one unit's per-beam residuals (Gaussian, fixed for a seed) into the model's vectors.
void drawUnitErrors(LidarModel& model, const UnitErrorSizes& sizes, std::uint64_t seed);

/// Direction (sensor frame: x forward, y left, z up) of beam `row` at column `col`. Column 0 looks
/// backwards (azimuth +180 deg); columns turn clockwise seen from above.
Eigen::Vector3d beamDirection(const LidarModel& m, int row, int col);

/// Time of column `col` in the sweep as a fraction 0..1 of the sweep period: the sweep starts facing
/// forward (azimuth 0, where KITTI's rings start and end) and turns clockwise seen from above
/// (right, back, left), so column 0 (backwards) is half-way through the sweep.
double columnSweepFraction(const LidarModel& m, int col);

struct ScanOptions {
  std::uint64_t seed = 1;
  std::uint64_t scan_index = 0;  ///< with the seed, decides the noise of this scan
  int threads = 2;
  /// Motion distortion: the sensor pose at the end of the sweep (the next scan's pose). When set,
  /// each column is cast from the pose interpolated between T_world_sensor and this one (translation
  /// linear, rotation slerp) at columnSweepFraction(), its points are in the sensor frame of that
  /// moment (as a real scanner gives them) and Scan::time_offset_s holds each point's time.
  std::optional<Eigen::Isometry3d> sweep_end;
  double sweep_period_s = 0.1;
  /// Moving vehicles, cast against together with the scene, at time_s (plus the column's time with
  /// motion distortion); nullptr: none.
  const MovingVehicles* vehicles = nullptr;
  double time_s = 0.0;  ///< the sweep's start time, on the vehicles' clock
};

/// One sweep from T_world_sensor (no motion during the sweep unless options.sweep_end). Points in the
/// sensor frame, ordered by beam (top first), then by column (column 0 backwards, then clockwise);
/// intensity in 0..1 from the surface reflectance and the incidence angle. Deterministic for (seed,
/// scan_index) whatever `threads`.
Scan simulateScan(const Scene& scene, const LidarModel& model, const Eigen::Isometry3d& T_world_sensor,
                  const ScanOptions& options);

}  // namespace suma::sim
