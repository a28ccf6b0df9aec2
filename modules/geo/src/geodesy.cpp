#include "suma/geo/geodesy.hpp"

#include <cmath>
#include <string>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include "suma/core/errors.hpp"

namespace suma::geo {

namespace {

void checkLatLon(double latitude_deg, double longitude_deg, const char* what) {
  if (!(std::abs(latitude_deg) <= 90.0) || !std::isfinite(longitude_deg)) {
    throw ConfigError(std::string(what) + ": latitude " + std::to_string(latitude_deg) + ", longitude " +
                      std::to_string(longitude_deg) + " is not a position (need |lat| <= 90, finite lon)");
  }
}

}  // namespace

LocalFrame::LocalFrame(const Geodetic& origin) : origin_(origin) {
  checkLatLon(origin.latitude_deg, origin.longitude_deg, "local frame origin");
  if (!std::isfinite(origin.altitude_m)) throw ConfigError("local frame origin: altitude is not finite");
  projection_ = std::make_shared<const GeographicLib::LocalCartesian>(
      origin.latitude_deg, origin.longitude_deg, origin.altitude_m, GeographicLib::Geocentric::WGS84());
}

Geodetic LocalFrame::toWgs84(const Eigen::Vector3d& enu) const {
  Geodetic g;
  projection_->Reverse(enu.x(), enu.y(), enu.z(), g.latitude_deg, g.longitude_deg, g.altitude_m);
  return g;
}

Eigen::Vector3d LocalFrame::toEnu(const Geodetic& p) const {
  Eigen::Vector3d enu;
  projection_->Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, enu.x(), enu.y(), enu.z());
  return enu;
}

int utmZone(double latitude_deg, double longitude_deg) {
  checkLatLon(latitude_deg, longitude_deg, "UTM zone");
  try {
    return GeographicLib::UTMUPS::StandardZone(latitude_deg, longitude_deg);
  } catch (const GeographicLib::GeographicErr& e) {
    throw ConfigError(std::string("UTM zone: ") + e.what());
  }
}

UtmCoordinate toUtm(double latitude_deg, double longitude_deg, int zone) {
  checkLatLon(latitude_deg, longitude_deg, "UTM");
  if (zone != kStandardZone && (zone < 0 || zone > 60)) {
    throw ConfigError("UTM: zone " + std::to_string(zone) + " (need 1..60, 0 for UPS)");
  }
  UtmCoordinate c;
  try {
    GeographicLib::UTMUPS::Forward(latitude_deg, longitude_deg, c.zone, c.north, c.easting_m, c.northing_m,
                                   c.convergence_deg, c.scale,
                                   zone == kStandardZone ? GeographicLib::UTMUPS::STANDARD : zone);
  } catch (const GeographicLib::GeographicErr& e) {
    throw ConfigError(std::string("UTM: ") + e.what());
  }
  return c;
}

LatLon fromUtm(const UtmCoordinate& c) {
  if (c.zone < 0 || c.zone > 60) {
    throw ConfigError("UTM: zone " + std::to_string(c.zone) + " (need 1..60, 0 for UPS)");
  }
  LatLon p;
  try {
    GeographicLib::UTMUPS::Reverse(c.zone, c.north, c.easting_m, c.northing_m, p.latitude_deg,
                                   p.longitude_deg);
  } catch (const GeographicLib::GeographicErr& e) {
    throw ConfigError(std::string("UTM: ") + e.what());
  }
  return p;
}

}  // namespace suma::geo
