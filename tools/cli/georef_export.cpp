#include "georef_export.hpp"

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

GeoExportOptions geoExportOptions(const Args& args) {
  GeoExportOptions o;
  if (const auto v = args.doubleList("--geo-origin", 3))
    o.origin = geo::checkedOrigin((*v)[0], (*v)[1], (*v)[2]);
  if (const auto v = args.doubleList("--lever-arm", 3))
    o.lever_arm = Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]);
  o.fixes_file = args.value("--fixes", "");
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
  result.georeference = geo::estimateGeoreference(poses, fixes.fixes, go);
  const geo::Georeferencer geo(result.georeference);
  fs::create_directories(out);
  auto path = [&](const char* name) {
    result.files.push_back(name);
    return (out / name).string();
  };
  const fs::path ply = run / "map.ply";
  long long las_points = -1;
  if (fs::exists(ply)) {
    result.las_points = geo::writeLasFromPly(ply.string(), path("map.las"), geo, poses);
    las_points = static_cast<long long>(result.las_points);
  }
  geo::writeTrajectoryGeojson(path("trajectory.geojson"), geo, poses,
                              readStatus((run / "stats.csv").string()));
  geo::writeTrajectoryKml(path("trajectory.kml"), geo, poses);
  geo::writeTumUtm(path("poses_utm_tum.txt"), geo, poses);
  geo::writeTumEnu(path("poses_enu_tum.txt"), geo, poses);
  geo::writeFixResiduals(path("gnss_residuals.csv"), geo);
  geo::writeGeorefJson(path("georef.json"), result.georeference, las_points);
  return result;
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
