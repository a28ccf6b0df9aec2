// suma export RUN_DIR: the georeferenced outputs of a finished `suma run` (docs/georeferencing.md).
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "georef_export.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma export RUN_DIR [--out DIR] [options]

Georeferences a finished run from its GNSS fixes (docs/georeferencing.md). Reads from RUN_DIR:
  poses_tum.txt    the trajectory (map frame), required
  gnss_fixes.csv   the fixes suma run kept from its input (or --fixes FILE), required
  map.ply          the surfel map, for map.las and map_enu.ply (skipped when absent)
  stats.csv        the scans' tracking status, for the GeoJSON (optional)
Writes to DIR (default RUN_DIR):
  georef.json          origin (WGS84), T_enu_map, UTM zone and EPSG, fixes used / rejected by reason,
                       residuals, horizontal and vertical uncertainty
  map.las              LAS 1.4 point format 7 in UTM (WKT in the LASF_Projection VLR), millimetres
  map_enu.ply          the surfel map in the local ENU frame at the origin (origin in its header)
  trajectory.geojson   RFC 7946 (lon, lat, height): the LineString and a Point per scan
  trajectory.kml       the LineString for Google Earth
  poses_utm_tum.txt    TUM format in UTM (easting northing height), orientation about grid north
  poses_enu_tum.txt    TUM format in the ENU frame at the origin
  gnss_residuals.csv   each fix beside the georeferenced antenna position at its time (inlier flag)

  --out DIR                where to write (default RUN_DIR)
  --fixes FILE             GNSS fixes as CSV (io/gnss_csv.hpp) instead of RUN_DIR/gnss_fixes.csv
  --geo-origin LAT,LON,ALT origin of the ENU frame (default: the first usable fix)
  --lever-arm X,Y,Z        the antenna in the sensor frame, metres (default: from the fixes file)
  --gnss-factors auto|on|off  bend the trajectory onto the fixes by GNSS position factors in a
                           pose graph (CHOLMOD), the map moved with each scan (poses_gnss_tum.txt:
                           the bent poses, map frame). auto (default): only when the rigid transform
                           does not explain the fixes (over 20 % of them outliers, or a residual
                           over 1.5 x their stated accuracy: a drifting trajectory)
  --no-gnss-factors        the same as --gnss-factors off

Exit status 1 with a message when the fixes cannot georeference the run (too few, on a line without
attitude, all rejected); nothing is written then.
)";

}  // namespace

int cmdExport(const std::vector<std::string>& argv) {
  Args args(argv, {"--out", "--fixes", "--geo-origin", "--lever-arm", "--gnss-factors"},
            {"--no-gnss-factors", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("expected one RUN_DIR (see --help)");
  const std::string run_dir = args.positionals()[0];
  const GeoExportOptions options = geoExportOptions(args);
  const GeoExportResult r = exportGeoreferenced(run_dir, args.value("--out", run_dir), options);
  std::cout << "suma export: " << describe(r) << "\n  " << r.las_points << " points in map.las; wrote";
  for (const auto& f : r.files) std::cout << " " << f;
  std::cout << "\n";
  return 0;
}

}  // namespace suma::cli
