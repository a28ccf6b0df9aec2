#pragma once
// Georeferenced outputs of a finished run (docs/georeferencing.md), shared by `suma run` (when the
// input has GNSS fixes) and `suma export RUN_DIR`.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "args.hpp"
#include "suma/geo/georef.hpp"

namespace suma::cli {

struct GeoExportOptions {
  std::optional<geo::Geodetic> origin;       ///< --geo-origin LAT,LON,ALT
  std::optional<Eigen::Vector3d> lever_arm;  ///< --lever-arm X,Y,Z: the antenna in the sensor frame
  std::string fixes_file;                    ///< --fixes FILE; default RUN_DIR/gnss_fixes.csv
};

/// --geo-origin (range-checked) and --lever-arm; UsageError / ConfigError naming the option.
GeoExportOptions geoExportOptions(const Args& args);

struct GeoExportResult {
  geo::Georeference georeference;
  std::size_t las_points = 0;
  std::vector<std::string> files;  ///< written, in out_dir
};

/// Reads RUN_DIR/poses_tum.txt, the fixes, RUN_DIR/map.ply and RUN_DIR/stats.csv (scan status; optional)
/// and writes georef.json, map.las, trajectory.geojson, trajectory.kml, poses_utm_tum.txt and
/// poses_enu_tum.txt into out_dir. Throws geo::GeorefError when the fixes cannot georeference the
/// run (then nothing is written), InputError for missing or bad files.
GeoExportResult exportGeoreferenced(const std::string& run_dir, const std::string& out_dir,
                                    const GeoExportOptions& options);

/// "georeferenced: EPSG:32632, 21 of 22 fixes used (1 rejected), residual RMS 0.12 m (horizontal 0.08 m)".
std::string describe(const geo::Georeference& g);

}  // namespace suma::cli
