#pragma once
// A GNSS position fix (WGS84), as datasets deliver them; georeferencing converts them later.
#include <cmath>

namespace suma {

struct GnssFix {
  double timestamp_s = 0.0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;             ///< above the ellipsoid or MSL, as the receiver reports
  double horizontal_accuracy_m = NAN;  ///< 1-sigma where known, NaN otherwise
  double vertical_accuracy_m = NAN;
  int num_satellites = -1;  ///< -1 where unknown
  int fix_mode = -1;        ///< receiver-specific position mode, -1 where unknown
};

}  // namespace suma
