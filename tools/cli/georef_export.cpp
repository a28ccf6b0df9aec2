#include "georef_export.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "suma/core/errors.hpp"
#include "suma/geo/georef_io.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::cli {

namespace {

namespace fs = std::filesystem;

/// stats.csv's status column, one per scan; empty when the file or the column is absent.
geo::ScanStatus readStatus(const std::string& path) {
  geo::ScanStatus out;
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return out;
  std::size_t col = 0;
  {
    std::istringstream h(line);
    std::string name;
    bool found = false;
    while (std::getline(h, name, ',')) {
      if (name == "status") {
        found = true;
        break;
      }
      ++col;
    }
    if (!found) return out;
  }
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::string field;
    for (std::size_t c = 0; c <= col && std::getline(r, field, ','); ++c) {
    }
    out.push_back(field);
  }
  return out;
}

}  // namespace

std::optional<double> gnssOdometrySigma(const Args& args) {
  if (!args.value("--gnss-odometry-sigma")) return std::nullopt;
  const double v = args.doubleValue("--gnss-odometry-sigma", 0.0);
  if (!(v > 0.0) || !std::isfinite(v))
    throw UsageError("--gnss-odometry-sigma expects a positive number of metres");
  return v;
}

GeoExportOptions geoExportOptions(const Args& args, bool online) {
  GeoExportOptions o;
  if (const auto v = args.doubleList("--geo-origin", 3))
    o.origin = geo::checkedOrigin((*v)[0], (*v)[1], (*v)[2]);
  if (const auto v = args.doubleList("--lever-arm", 3))
    o.lever_arm = Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  o.fixes_file = args.value("--fixes", "");
  const std::string f = args.value("--gnss-factors", online ? "online" : "auto");
  if (online && f == "online") {
    o.gnss_factors = GeoExportOptions::Factors::Online;
  } else if (f == "auto") {
    o.gnss_factors = GeoExportOptions::Factors::Auto;
  } else if (f == "on") {
    o.gnss_factors = GeoExportOptions::Factors::On;
  } else if (f == "off") {
    o.gnss_factors = GeoExportOptions::Factors::Off;
  } else {
    throw UsageError(std::string("--gnss-factors expects ") + (online ? "online, " : "") +
                     "auto, on or off, got '" + f + "'");
  }
  if (args.flag("--no-gnss-factors")) o.gnss_factors = GeoExportOptions::Factors::Off;
  if (online) o.odometry_sigma_m = gnssOdometrySigma(args);
  return o;
}

GeoExportResult exportGeoreferenced(const std::string& run_dir, const std::string& out_dir,
                                    const GeoExportOptions& options) {
  const fs::path run(run_dir), out(out_dir);
  const std::string poses_path = (run / "poses_tum.txt").string();
  if (!fs::exists(poses_path)) {
    throw InputError(poses_path, InputError::kNoFrame, "missing: is this the output directory of suma run?");
  }
  const Trajectory poses = io::readTumTrajectory(poses_path);
  const std::string fixes_path =
      options.fixes_file.empty() ? (run / "gnss_fixes.csv").string() : options.fixes_file;
  if (!fs::exists(fixes_path)) {
    throw InputError(fixes_path, InputError::kNoFrame,
                     "no GNSS fixes: suma run writes gnss_fixes.csv when its input has fixes; give others "
                     "with --fixes FILE (CSV: time_s, lat_deg, lon_deg, alt_m, ...)");
  }
  const io::GnssCsv fixes = io::readGnssCsv(fixes_path);
  geo::GeorefOptions go;
  go.origin = options.origin;
  if (fixes.T_sensor_gnss) go.T_sensor_gnss = *fixes.T_sensor_gnss;
  if (options.lever_arm) go.T_sensor_gnss.translation() = *options.lever_arm;

  GeoExportResult result;
  result.rigid = geo::estimateGeoreference(poses, fixes.fixes, go);
  Trajectory out_poses = poses;
  std::vector<Eigen::Isometry3d> corrections;
  bool bend = options.gnss_factors == GeoExportOptions::Factors::On;
  if (options.gnss_factors == GeoExportOptions::Factors::Auto) {
    const auto why = geo::gnssFactorsNeeded(result.rigid);
    bend = why.has_value();
    result.factors_reason = why ? *why : "the rigid transform explains the fixes";
  } else if (options.gnss_factors == GeoExportOptions::Factors::Online) {
    result.factors_reason = options.online_summary;
    result.online = true;
  } else {
    result.factors_reason = bend ? "--gnss-factors on" : "--gnss-factors off";
  }
  if (bend) {
    result.factors = geo::georeferenceWithGnssFactors(poses, fixes.fixes, go);
    out_poses = result.factors->poses;
    corrections = result.factors->corrections;
    result.georeference = result.factors->georeference;
  } else {
    result.georeference = result.rigid;
  }
  const geo::Georeferencer geo(result.georeference);
  fs::create_directories(out);
  auto path = [&](const char* name) {
    result.files.push_back(name);
    return (out / name).string();
  };
  const fs::path ply = run / "map.ply";
  long long las_points = -1;
  if (fs::exists(ply)) {
    result.las_points = geo::writeLasFromPly(ply.string(), path("map.las"), geo, out_poses, corrections);
    las_points = static_cast<long long>(result.las_points);
    geo::writeEnuPlyFromPly(ply.string(), path("map_enu.ply"), geo, corrections);
  }
  geo::writeTrajectoryGeojson(path("trajectory.geojson"), geo, out_poses,
                              readStatus((run / "stats.csv").string()));
  geo::writeTrajectoryKml(path("trajectory.kml"), geo, out_poses);
  geo::writeTumUtm(path("poses_utm_tum.txt"), geo, out_poses);
  geo::writeTumEnu(path("poses_enu_tum.txt"), geo, out_poses);
  geo::writeFixResiduals(path("gnss_residuals.csv"), geo);
  if (result.factors) {
    io::writeTumTrajectory(path("poses_gnss_tum.txt"), out_poses);
  } else {
    fs::remove(out / "poses_gnss_tum.txt");  // an earlier export's: it would claim a bend
  }
  geo::writeGeorefJson(path("georef.json"), result.georeference, las_points,
                       result.factors ? &*result.factors : nullptr, result.factors_reason,
                       options.gnss_factors == GeoExportOptions::Factors::Online);
  return result;
}

std::string describe(const GeoExportResult& r) {
  std::string s = describe(r.georeference);
  if (r.factors) {
    char buf[200];
    std::snprintf(
        buf, sizeof buf, "; GNSS factors: %zu (%zu down-weighted, %d rounds), scans moved up to %.3f m",
        r.factors->factors, r.factors->downweighted, r.factors->rounds, r.factors->max_correction_m);
    s += buf + (" (" + r.factors_reason + ")");
  } else if (r.online) {
    s += "; " + r.factors_reason;
  } else {
    s += "; no GNSS factors (" + r.factors_reason + ")";
  }
  return s;
}

std::string describe(const geo::Georeference& g) {
  char buf[400];
  std::snprintf(
      buf, sizeof buf,
      "georeferenced: EPSG:%d (UTM %d%c), %zu of %zu fixes used (%zu rejected, %zu outliers), gravity "
      "%s, residual RMS %.3f m (horizontal %.3f m, max %.3f m)",
      g.epsg, g.utm_zone, g.north ? 'N' : 'S', g.fixes_used, g.fixes_total, geo::total(g.rejected),
      g.fixes_outliers, geo::toString(g.gravity), g.residual_rms_m, g.residual_horizontal_rms_m,
      g.residual_horizontal_max_m);
  return buf;
}

}  // namespace suma::cli
