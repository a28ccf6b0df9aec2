#pragma once
// A GNSS position fix (WGS84), as datasets deliver them; georeferencing converts them later
// (geo::screenFix says which are usable, geo::estimateGeoreference uses them).
#include <cmath>

namespace suma {

/// NMEA GGA fix quality (the scale every source is mapped onto; -1 where the source has none).
namespace gnss_quality {
inline constexpr int kUnknown = -1;
inline constexpr int kInvalid = 0;  ///< no fix: rejected
inline constexpr int kGps = 1;      ///< autonomous (SPS)
inline constexpr int kDgps = 2;
inline constexpr int kPps = 3;
inline constexpr int kRtkFixed = 4;
inline constexpr int kRtkFloat = 5;
inline constexpr int kDeadReckoning = 6;  ///< estimated: rejected
inline constexpr int kManual = 7;         ///< manual input: rejected
inline constexpr int kSimulation = 8;
}  // namespace gnss_quality

struct GnssFix {
  double timestamp_s = 0.0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;             ///< above the ellipsoid or MSL, as the receiver reports
  double horizontal_accuracy_m = NAN;  ///< 1-sigma where known, NaN otherwise
  double vertical_accuracy_m = NAN;
  int num_satellites = -1;               ///< -1 where unknown
  int fix_mode = -1;                     ///< receiver-specific position mode, -1 where unknown
  int quality = gnss_quality::kUnknown;  ///< GGA fix quality (gnss_quality), kUnknown where not reported
  double hdop = NAN;                     ///< horizontal dilution of precision, NaN where not reported
  /// NMEA RMC / GLL status: 'A' valid, 'V' void (the receiver's navigation warning), 0 where not
  /// reported. A 'V' fix is rejected (geo::rejectReason).
  char nmea_status = 0;
  /// Attitude of the receiver's frame (an INS such as KITTI's OXTS), radians: R_enu_gnss =
  /// Rz(yaw) Ry(pitch) Rx(roll). NaN where the source has no attitude. Georeferencing takes gravity
  /// (roll, pitch) from it; yaw comes from the positions.
  double roll_rad = NAN;
  double pitch_rad = NAN;
};

}  // namespace suma
