#pragma once
// The georeferenced outputs (docs/georeferencing.md): georef.json, map.las (LAS 1.4 in UTM),
// trajectory.geojson (RFC 7946), trajectory.kml and poses in UTM and ENU (TUM format).
#include <string>
#include <vector>

#include "suma/core/trajectory.hpp"
#include "suma/geo/georef.hpp"
#include "suma/geo/gnss_factors.hpp"

namespace suma::geo {

/// The OGC WKT (version 1, EPSG's text) of WGS 84 / UTM zone `zone` north or south (EPSG 326zz /
/// 327zz). Throws ConfigError for zone 0 (UPS: not written) or out of 1..60.
std::string utmWkt(int zone, bool north);

/// georef.json: origin, T_enu_map, zone and EPSG, fix counts (used, each rejection reason),
/// residuals, uncertainties. `map_points` is how many points map.las holds (omitted when negative).
/// `factors`: the GNSS factors' result when the trajectory was bent onto the fixes (else null).
void writeGeorefJson(const std::string& path, const Georeference& g, long long map_points = -1,
                     const GnssFactorResult* factors = nullptr, const std::string& factors_reason = "",
                     bool online_factors = false);

/// Per-scan tracking status ("tracked", "lost", ...) beside `poses`; empty: none known.
using ScanStatus = std::vector<std::string>;

/// RFC 7946: a FeatureCollection with a LineString (lon, lat, ellipsoidal height) of the sensor's
/// positions and a Point per scan (properties: scan, time_s, status); no "crs" member.
void writeTrajectoryGeojson(const std::string& path, const Georeferencer& geo, const Trajectory& poses,
                            const ScanStatus& status = {});
/// KML 2.2: the same LineString, clamped to the ground (KML altitudes are above the geoid, ours
/// above the ellipsoid).
void writeTrajectoryKml(const std::string& path, const Georeferencer& geo, const Trajectory& poses);

/// TUM format (time x y z qx qy qz qw): in UTM (easting, northing, ellipsoidal height; orientation
/// about the grid axes) or in the ENU frame at the origin.
void writeTumUtm(const std::string& path, const Georeferencer& geo, const Trajectory& poses);
void writeTumEnu(const std::string& path, const Georeferencer& geo, const Trajectory& poses);

/// gnss_residuals.csv: every fix the estimate paired with the trajectory: time, the fix (lat, lon,
/// height) and the georeferenced antenna position at its time, inlier flag. For independent checks.
void writeFixResiduals(const std::string& path, const Georeferencer& geo);

/// map.las from map.ply (the surfel PLY `suma run` writes, pipeline/map_export.hpp), streamed in
/// both files: LAS 1.4 point format 7 in UTM (EPSG of the georeference) with the WKT in the
/// LASF_Projection VLR (record 2112) and the global-encoding WKT bit, scale 0.001 m; RGB by height;
/// GPS time: the creating scan's timestamp (from `poses`, 0 where unknown); point source id: that
/// scan's index (mod 65536); extra bytes radius, stability and the normal in ENU (float32).
/// `corrections` (map frame, per scan; empty: none): each surfel is moved by its creating scan's,
/// the poses' change by the GNSS factors (surfels follow their scan's pose, as in the pipeline).
/// Returns the number of points. Throws InputError for a PLY that is not suma's surfel layout.
std::size_t writeLasFromPly(const std::string& ply_path, const std::string& las_path,
                            const Georeferencer& geo, const Trajectory& poses,
                            const std::vector<Eigen::Isometry3d>& corrections = {});

/// map_enu.ply from map.ply: the same surfel layout, positions and normals in the local ENU frame
/// at the georeference's origin (float32: sub-millimetre within 8 km of it), the origin (WGS84
/// latitude, longitude, ellipsoidal height) and the UTM EPSG code in header comments. Streamed;
/// written as OUT.part and renamed when complete. `corrections` as for writeLasFromPly. Returns the
/// number of points.
std::size_t writeEnuPlyFromPly(const std::string& ply_path, const std::string& out_path,
                               const Georeferencer& geo,
                               const std::vector<Eigen::Isometry3d>& corrections = {});

}  // namespace suma::geo
