#pragma once
// Georeferencing a SLAM map: which GNSS fixes are usable, and the rigid transform from the map frame
// to a local east-north-up frame (and so to WGS84 and UTM), estimated robustly from the fixes
// (docs/georeferencing.md).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/errors.hpp"
#include "suma/core/gnss.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/geo/geodesy.hpp"

namespace suma::geo {

/// The fixes cannot determine the transform (too few, collinear, all outliers): what and why.
class GeorefError : public Error {
 public:
  using Error::Error;
};

/// Why `fix` cannot be used (NaN or empty position, out of range, NMEA status V, quality 0 / dead
/// reckoning / manual, a non-positive accuracy), or nullopt when it can.
std::optional<std::string> rejectReason(const GnssFix& fix);

/// Reasons and their counts, in a stable order.
using RejectCounts = std::map<std::string, std::size_t>;
std::size_t total(const RejectCounts& c);

/// A user's origin: latitude in [-90, 90], longitude in [-180, 180], altitude in [-1000, 10000] m,
/// all finite. Throws ConfigError naming what is out of range.
Geodetic checkedOrigin(double latitude_deg, double longitude_deg, double altitude_m);

enum class Gravity {
  kAttitude,  ///< from the fixes' roll and pitch (an INS): the map is levelled, yaw fitted (4 DOF)
  kFitted,    ///< no attitude: all 6 DOF from the positions (needs fixes that do not lie on a line)
};
const char* toString(Gravity g);

struct GeorefOptions {
  std::optional<Geodetic> origin;  ///< of the ENU frame; default: the first usable fix
  /// The receiver's frame in the sensor frame (translation: the antenna lever arm).
  Eigen::Isometry3d T_sensor_gnss = Eigen::Isometry3d::Identity();
  bool use_attitude = true;  ///< where every usable fix has roll and pitch
  /// An inlier's horizontal residual is within max(inlier_threshold_m, inlier_sigmas * sigma), its
  /// vertical one within twice that; sigma: the fix's horizontal accuracy, or where unknown the
  /// inliers' own scale (from the median residual).
  double inlier_threshold_m = 3.0;
  double inlier_sigmas = 3.5;
  std::size_t min_fixes = 4;          ///< inliers needed
  double min_extent_m = 3.0;          ///< RMS spread of the antenna positions along their main axis
  double min_lateral_spread_m = 1.5;  ///< kFitted: RMS spread across the main axis
  double max_scan_gap_s = 0.5;        ///< a fix between two scans further apart is not interpolated
  int ransac_iterations = 400;
  std::uint64_t seed = 1;
};

/// One usable fix as the estimate saw it.
struct FixResidual {
  double timestamp_s = 0.0;
  Geodetic fix;                                           ///< as the receiver reported it
  Eigen::Vector3d antenna_map = Eigen::Vector3d::Zero();  ///< the antenna at the fix's time, map frame
  Eigen::Vector3d fix_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d residual_enu = Eigen::Vector3d::Zero();  ///< fix - T_enu_map * antenna
  double sigma_h_m = NAN, sigma_v_m = NAN;                 ///< the fix's accuracies, NaN unknown
  bool inlier = false;
};

struct Georeference {
  Geodetic origin;
  Eigen::Isometry3d T_enu_map = Eigen::Isometry3d::Identity();
  int utm_zone = 0;
  bool north = true;
  int epsg = 0;  ///< 326zz / 327zz (UTM), 32661 / 32761 (UPS)
  Gravity gravity = Gravity::kFitted;
  std::size_t fixes_total = 0;     ///< given
  std::size_t fixes_used = 0;      ///< inliers of the final fit
  std::size_t fixes_outliers = 0;  ///< usable and paired, but rejected by the robust fit
  RejectCounts rejected;           ///< every fix not used, by reason (outliers included)
  double residual_rms_m = 0.0;     ///< 3D, inliers
  double residual_horizontal_rms_m = 0.0, residual_vertical_rms_m = 0.0;
  double residual_horizontal_max_m = 0.0;
  /// 1-sigma of a map point's position from the transform's own uncertainty (from the residuals, at
  /// the farthest fix from the fixes' centroid; fixes taken as independent, so optimistic for the
  /// correlated errors of real receivers).
  double horizontal_uncertainty_m = 0.0, vertical_uncertainty_m = 0.0;
  std::vector<FixResidual> residuals;
};

/// T_map_sensor at time t, linear in translation and slerp in rotation between the two scans around
/// it; nullopt outside the trajectory or between scans more than max_gap_s apart.
std::optional<Eigen::Isometry3d> interpolatePose(const Trajectory& poses, double t, double max_gap_s);

/// The map-to-ENU transform from the fixes and the map-frame trajectory (T_map_sensor per scan).
/// RANSAC over minimal samples, then iteratively re-fitted (weighted Horn / Umeyama without scale)
/// on the inliers. Throws GeorefError when it cannot be determined, ConfigError for a bad origin.
Georeference estimateGeoreference(const Trajectory& map_poses, const std::vector<GnssFix>& fixes,
                                  const GeorefOptions& options = {});

/// Map points to the Earth through a Georeference: ENU, WGS84 and UTM in the origin's zone.
class Georeferencer {
 public:
  explicit Georeferencer(const Georeference& g);
  const Georeference& georeference() const { return g_; }
  Eigen::Vector3d toEnu(const Eigen::Vector3d& p_map) const { return g_.T_enu_map * p_map; }
  Geodetic toWgs84(const Eigen::Vector3d& p_map) const { return frame_.toWgs84(toEnu(p_map)); }
  /// Easting, northing (zone of the origin, even where the point lies in the next one) and the
  /// ellipsoidal height.
  Eigen::Vector3d toUtm(const Eigen::Vector3d& p_map) const;
  /// T_utm_sensor: position in UTM, orientation about the grid axes (meridian convergence applied).
  Eigen::Isometry3d poseToUtm(const Eigen::Isometry3d& T_map_sensor) const;

 private:
  Georeference g_;
  LocalFrame frame_;
};

}  // namespace suma::geo
