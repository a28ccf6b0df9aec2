#pragma once
// Geodetic conversions on the WGS84 ellipsoid, by GeographicLib: a local east-north-up frame at an
// origin, and UTM/UPS. Every geodetic conversion of the project lives here (the KITTI devkit's
// Mercator in io is a dataset convention, not geodesy). GeographicLib stays out of this header.
#include <memory>

#include <Eigen/Core>

namespace GeographicLib {
class LocalCartesian;
}

namespace suma::geo {

/// A position on WGS84: degrees, altitude in metres above the ellipsoid.
struct Geodetic {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};

/// The local tangent frame at `origin`: x east, y north, z up (metres), exact (through Earth-centred
/// coordinates), not the flat-earth approximation. Copies share the immutable projection.
class LocalFrame {
 public:
  /// Throws ConfigError for a non-finite origin or a latitude outside [-90, 90].
  explicit LocalFrame(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  Geodetic toWgs84(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d toEnu(const Geodetic& position) const;

 private:
  Geodetic origin_;
  std::shared_ptr<const GeographicLib::LocalCartesian> projection_;
};

/// A UTM (zones 1..60) or UPS (zone 0, the polar caps) coordinate.
struct UtmCoordinate {
  int zone = 0;
  bool north = true;  ///< hemisphere
  double easting_m = 0.0;
  double northing_m = 0.0;
  double convergence_deg = 0.0;  ///< toUtm: bearing of grid north, clockwise from true north
  double scale = 1.0;            ///< toUtm: the projection's point scale
};

struct LatLon {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
};

/// toUtm's default: the zone the position itself falls in.
inline constexpr int kStandardZone = -1;

/// The standard zone of a position: UTM 1..60 with the Norway and Svalbard exceptions; 0 (UPS)
/// north of 84 deg and south of -80 deg. Throws ConfigError for an invalid position.
int utmZone(double latitude_deg, double longitude_deg);

/// The position in `zone` (default: its standard zone). A map gives the zone of its origin here so
/// that all of its points lie in one zone. Throws ConfigError for an invalid position, or where the
/// position lies too far from the zone for UTM/UPS.
UtmCoordinate toUtm(double latitude_deg, double longitude_deg, int zone = kStandardZone);

/// The inverse of toUtm. Throws ConfigError for an invalid zone or a coordinate out of its range.
LatLon fromUtm(const UtmCoordinate& c);

}  // namespace suma::geo
