#pragma once
// Georeferenced outputs of a finished run (docs/georeferencing.md), shared by `suma run` (when the
// input has GNSS fixes) and `suma export RUN_DIR`.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "args.hpp"
#include "suma/geo/georef.hpp"
#include "suma/geo/gnss_factors.hpp"

namespace suma::cli {

struct GeoExportOptions {
  std::optional<geo::Geodetic> origin;       ///< --geo-origin LAT,LON,ALT
  std::optional<Eigen::Vector3d> lever_arm;  ///< --lever-arm X,Y,Z: the antenna in the sensor frame
  std::string fixes_file;                    ///< --fixes FILE; default RUN_DIR/gnss_fixes.csv
  /// --gnss-factors auto|on|off (--no-gnss-factors = off): auto bends the trajectory onto the fixes
  /// only when the rigid transform does not explain them (geo::gnssFactorsNeeded).
  /// online (suma run's default): the factors ran in the online pose graph during the run, so the
  /// written trajectory is already bent and the export only places it rigidly (decision 86).
  enum class Factors { Auto, On, Off, Online } gnss_factors = Factors::Auto;
  std::string online_summary;  ///< Online: what the online factors did (georef.json's reason)
  /// --gnss-odometry-sigma (online only; gnssOdometrySigma).
  std::optional<double> odometry_sigma_m;
};

/// --geo-origin (range-checked), --lever-arm, --fixes, --gnss-factors, --no-gnss-factors;
/// UsageError / ConfigError naming the option. `online`: `--gnss-factors online` is accepted and
/// the default (suma run), and --gnss-odometry-sigma is read.
GeoExportOptions geoExportOptions(const Args& args, bool online = false);

/// --gnss-odometry-sigma M (online GNSS factors: priors from the first estimate at this odometry
/// sigma, decision 110), nullopt when not given; UsageError unless a positive finite number.
std::optional<double> gnssOdometrySigma(const Args& args);

struct GeoExportResult {
  geo::Georeference georeference;  ///< of the written trajectory (after the GNSS factors, if on)
  geo::Georeference rigid;         ///< the rigid estimate on the run's own trajectory
  std::optional<geo::GnssFactorResult> factors;
  std::string factors_reason;  ///< why the factors ran or did not
  bool online = false;         ///< the factors ran online, during the run (factors_reason says what they did)
  std::size_t las_points = 0;
  std::vector<std::string> files;  ///< written, in out_dir
};

/// Reads RUN_DIR/poses_tum.txt, the fixes, RUN_DIR/map.ply and RUN_DIR/stats.csv (scan status; optional)
/// and writes georef.json, map.las, trajectory.geojson, trajectory.kml, poses_utm_tum.txt,
/// poses_enu_tum.txt, gnss_residuals.csv and (GNSS factors on) poses_gnss_tum.txt into out_dir:
/// the trajectory rigidly placed on the fixes, then (on by default) bent onto them by GNSS factors
/// in the pose graph and placed again, the map moved with it. Throws geo::GeorefError when the fixes cannot
/// georeference the run (then nothing is written), InputError for missing or bad files.
GeoExportResult exportGeoreferenced(const std::string& run_dir, const std::string& out_dir,
                                    const GeoExportOptions& options);

/// "georeferenced: EPSG:32632, 21 of 22 fixes used (1 rejected), residual RMS 0.12 m (horizontal 0.08 m)".
std::string describe(const geo::Georeference& g);
/// The same with the GNSS factors' line.
std::string describe(const GeoExportResult& r);

}  // namespace suma::cli
