#include "suma/geo/georef_io.hpp"

#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

#include "suma/core/json.hpp"

namespace suma::geo {

namespace {

std::ofstream openOut(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, InputError::kNoFrame, "cannot write (check the directory and permissions)");
  return f;
}

void finish(std::ofstream& f, const std::string& path) {
  f.flush();
  if (!f) throw InputError(path, InputError::kNoFrame, "write error");
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

/// lon, lat, height: 1e-9 degree (0.1 mm) and millimetres.
std::string lonLatAlt(const Geodetic& g, const char* sep) {
  return fixed(g.longitude_deg, 9) + sep + fixed(g.latitude_deg, 9) + sep + fixed(g.altitude_m, 3);
}

void writeTum(const std::string& path, const Trajectory& poses, const std::string& comment,
              const std::function<Eigen::Isometry3d(const Eigen::Isometry3d&)>& to) {
  auto f = openOut(path);
  f << "# " << comment << "\n";
  for (const auto& p : poses) {
    const Eigen::Isometry3d T = to(p.T_world_sensor);
    const Eigen::Quaterniond q(T.linear());
    f << fixed(p.timestamp_s, 9) << " " << fixed(T.translation().x(), 4) << " "
      << fixed(T.translation().y(), 4) << " " << fixed(T.translation().z(), 4) << " " << fixed(q.x(), 9)
      << " " << fixed(q.y(), 9) << " " << fixed(q.z(), 9) << " " << fixed(q.w(), 9) << "\n";
  }
  finish(f, path);
}

}  // namespace

std::string utmWkt(int zone, bool north) {
  if (zone < 1 || zone > 60) {
    throw ConfigError(
        "UTM WKT: zone " + std::to_string(zone) +
        (zone == 0 ? " is UPS (polar), which the LAS writer does not support" : " (need 1..60)"));
  }
  const std::string z = std::to_string(zone) + (north ? "N" : "S");
  const int epsg = (north ? 32600 : 32700) + zone;
  return "PROJCS[\"WGS 84 / UTM zone " + z +
         "\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,"
         "AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,"
         "AUTHORITY[\"EPSG\",\"8901\"]],UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\",\"9122\"]],"
         "AUTHORITY[\"EPSG\",\"4326\"]],PROJECTION[\"Transverse_Mercator\"],"
         "PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\"," +
         std::to_string(6 * zone - 183) +
         "],PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],"
         "PARAMETER[\"false_northing\"," +
         (north ? "0" : "10000000") +
         "],UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH],"
         "AUTHORITY[\"EPSG\",\"" +
         std::to_string(epsg) + "\"]]";
}

void writeGeorefJson(const std::string& path, const Georeference& g, long long map_points,
                     const GnssFactorResult* factors, const std::string& factors_reason,
                     bool online_factors) {
  auto f = openOut(path);
  auto num = [](double v) { return jsonNumber(v); };
  f << "{\n  \"origin\": {\"latitude_deg\": " << num(g.origin.latitude_deg)
    << ", \"longitude_deg\": " << num(g.origin.longitude_deg)
    << ", \"ellipsoidal_height_m\": " << num(g.origin.altitude_m) << ", \"datum\": \"WGS84\"},\n";
  f << "  \"T_enu_map\": [";
  for (int r = 0; r < 4; ++r) {
    f << (r ? ", [" : "[");
    for (int c = 0; c < 4; ++c) f << (c ? ", " : "") << num(g.T_enu_map.matrix()(r, c));
    f << "]";
  }
  f << "],\n";
  f << "  \"enu\": \"x east, y north, z up (m), local tangent frame at the origin (exact, through ECEF)\",\n";
  f << "  \"utm\": {\"zone\": " << g.utm_zone << ", \"hemisphere\": \"" << (g.north ? "north" : "south")
    << "\", \"epsg\": " << g.epsg << ", \"heights\": \"ellipsoidal (WGS84)\"},\n";
  f << "  \"gravity\": " << jsonString(toString(g.gravity)) << ",\n";
  f << "  \"fixes\": {\"total\": " << g.fixes_total << ", \"used\": " << g.fixes_used
    << ", \"outliers\": " << g.fixes_outliers << ", \"rejected\": " << total(g.rejected)
    << ", \"rejected_by_reason\": {";
  bool first = true;
  for (const auto& [why, n] : g.rejected) {
    f << (first ? "" : ", ") << jsonString(why) << ": " << n;
    first = false;
  }
  f << "}},\n";
  f << "  \"residual_rms_m\": " << num(g.residual_rms_m)
    << ",\n  \"residual_horizontal_rms_m\": " << num(g.residual_horizontal_rms_m)
    << ",\n  \"residual_vertical_rms_m\": " << num(g.residual_vertical_rms_m)
    << ",\n  \"residual_horizontal_max_m\": " << num(g.residual_horizontal_max_m)
    << ",\n  \"horizontal_uncertainty_m\": " << num(g.horizontal_uncertainty_m)
    << ",\n  \"vertical_uncertainty_m\": " << num(g.vertical_uncertainty_m);
  if (map_points >= 0) f << ",\n  \"map_las_points\": " << map_points;
  f << ",\n  \"gnss_factors\": ";
  if (factors) {
    f << "{\"enabled\": true, \"factors\": " << factors->factors
      << ", \"downweighted\": " << factors->downweighted << ", \"rounds\": " << factors->rounds
      << ", \"max_correction_m\": " << num(factors->max_correction_m)
      << ", \"optimiser\": " << jsonString(factors->stop) << ", \"reason\": " << jsonString(factors_reason)
      << "}";
  } else {
    // online: the factors ran in the run's own pose graph (the trajectory given is already bent).
    f << "{\"enabled\": false, " << (online_factors ? "\"online\": true, " : "")
      << "\"reason\": " << jsonString(factors_reason) << "}";
  }
  f << "\n}\n";
  finish(f, path);
}

void writeTrajectoryGeojson(const std::string& path, const Georeferencer& geo, const Trajectory& poses,
                            const ScanStatus& status) {
  auto f = openOut(path);
  std::vector<Geodetic> w;
  w.reserve(poses.size());
  for (const auto& p : poses) w.push_back(geo.toWgs84(p.T_world_sensor.translation()));
  f << "{\"type\": \"FeatureCollection\", \"features\": [\n";
  f << "{\"type\": \"Feature\", \"properties\": {\"name\": \"trajectory\", \"scans\": " << poses.size()
    << ", \"epsg_of_map_las\": " << geo.georeference().epsg
    << "}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [";
  for (std::size_t i = 0; i < w.size(); ++i) f << (i ? ", [" : "[") << lonLatAlt(w[i], ", ") << "]";
  f << "]}}";
  for (std::size_t i = 0; i < w.size(); ++i) {
    f << ",\n{\"type\": \"Feature\", \"properties\": {\"scan\": " << i
      << ", \"time_s\": " << jsonNumber(poses[i].timestamp_s)
      << ", \"status\": " << jsonString(i < status.size() ? status[i] : "unknown")
      << "}, \"geometry\": {\"type\": \"Point\", \"coordinates\": [" << lonLatAlt(w[i], ", ") << "]}}";
  }
  f << "\n]}\n";
  finish(f, path);
}

void writeTrajectoryKml(const std::string& path, const Georeferencer& geo, const Trajectory& poses) {
  auto f = openOut(path);
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
    << "<Document>\n<name>suma trajectory</name>\n"
    << "<Style id=\"track\"><LineStyle><color>ff1e1edc</color><width>3</width></LineStyle></Style>\n"
    << "<Placemark>\n<name>trajectory (" << poses.size() << " scans)</name>\n<styleUrl>#track</styleUrl>\n"
    << "<LineString>\n<tessellate>1</tessellate>\n<altitudeMode>clampToGround</"
       "altitudeMode>\n<coordinates>\n";
  for (const auto& p : poses) f << lonLatAlt(geo.toWgs84(p.T_world_sensor.translation()), ",") << "\n";
  f << "</coordinates>\n</LineString>\n</Placemark>\n</Document>\n</kml>\n";
  finish(f, path);
}

void writeTumUtm(const std::string& path, const Georeferencer& geo, const Trajectory& poses) {
  const Georeference& g = geo.georeference();
  writeTum(path, poses,
           "timestamp easting northing ellipsoidal_height qx qy qz qw; EPSG:" + std::to_string(g.epsg) +
               " (UTM zone " + std::to_string(g.utm_zone) + (g.north ? "N" : "S") +
               "), orientation about the grid axes",
           [&](const Eigen::Isometry3d& T) { return geo.poseToUtm(T); });
}

void writeTumEnu(const std::string& path, const Georeferencer& geo, const Trajectory& poses) {
  const Geodetic& o = geo.georeference().origin;
  std::ostringstream c;
  c << std::setprecision(12) << "timestamp x_east y_north z_up qx qy qz qw; ENU at WGS84 lat "
    << o.latitude_deg << " lon " << o.longitude_deg << " h " << o.altitude_m << " (ellipsoidal)";
  writeTum(path, poses, c.str(),
           [&](const Eigen::Isometry3d& T) { return geo.georeference().T_enu_map * T; });
}

void writeFixResiduals(const std::string& path, const Georeferencer& geo) {
  auto f = openOut(path);
  f << "time_s,fix_lat_deg,fix_lon_deg,fix_height_m,est_lat_deg,est_lon_deg,est_height_m,inlier\n";
  for (const FixResidual& r : geo.georeference().residuals) {
    const Geodetic e = geo.toWgs84(r.antenna_map);
    f << fixed(r.timestamp_s, 9) << "," << fixed(r.fix.latitude_deg, 11) << ","
      << fixed(r.fix.longitude_deg, 11) << "," << fixed(r.fix.altitude_m, 4) << ","
      << fixed(e.latitude_deg, 11) << "," << fixed(e.longitude_deg, 11) << "," << fixed(e.altitude_m, 4)
      << "," << (r.inlier ? 1 : 0) << "\n";
  }
  finish(f, path);
}

}  // namespace suma::geo
