#pragma once
// GNSS fixes as CSV: the simulator's gnss.csv and the fixes `suma run` keeps in its output directory
// for `suma export`. One header line names the columns; time_s, lat_deg, lon_deg and alt_m are
// required, the others optional (horizontal_accuracy_m, vertical_accuracy_m, quality, hdop,
// num_satellites, fix_mode, roll_rad, pitch_rad). An empty field is "not reported" (NaN, or -1 for the
// integers), so an empty position reaches geo::screenFix and is rejected there with its reason.
// Lines starting with '#' are comments, except "# T_sensor_gnss: 12 numbers" (3x4 row-major: the
// receiver's frame in the sensor frame, its translation the antenna lever arm).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/gnss.hpp"

namespace suma::io {

struct GnssCsv {
  std::vector<GnssFix> fixes;
  std::optional<Eigen::Isometry3d> T_sensor_gnss;
};

/// Throws InputError naming the file and line for a missing required column, a text that is not a
/// number, or a wrong field count.
GnssCsv readGnssCsv(const std::string& path);

/// Writes every column (full precision); throws InputError if the file cannot be written.
void writeGnssCsv(const std::string& path, const std::vector<GnssFix>& fixes,
                  const std::optional<Eigen::Isometry3d>& T_sensor_gnss = std::nullopt);

}  // namespace suma::io
