#include "suma/core/sensor.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/errors.hpp"
#include "suma/core/units.hpp"

namespace suma {

namespace {
struct Preset {
  const char* name;
  int width, height;
  double up, down, min_r, max_r;
};
// Vertical fields of view: the data sheets' outermost beams plus about half a beam spacing, so the
// outermost rings fall inside the image (VLP-16: rings at +-15 deg land on row centres). KITTI: the
// paper's +3 .. -25 deg raised with the beams by the reader's 0.205 deg elevation correction
// (decision 118), so that every beam falls in the row the paper's image gives it. Widths: KITTI 900 as
// the original SuMa (0.4 deg, about 4 returns per pixel); Velodyne 1800 (0.2 deg at 10 Hz); Ouster 1024 mode.
constexpr Preset kPresets[] = {
    {"kitti_hdl64", 900, 64, 3.0 + kKittiHdl64ElevationCorrectionDeg,
     -25.0 + kKittiHdl64ElevationCorrectionDeg, 2.0, 75.0},
    {"vlp16", 1800, 16, 16.0, -16.0, 0.5, 75.0},
    {"vlp32c", 1800, 32, 15.5, -25.5, 0.5, 75.0},
    {"os1_64", 1024, 64, 16.9, -16.9, 0.5, 75.0},
    {"os1_128", 1024, 128, 22.7, -22.7, 0.5, 75.0},
};
}  // namespace

double SensorGeometry::pixelAngleRad() const {
  return std::max(2.0 * kPi / width, deg2rad(fovDeg()) / height);
}

void SensorGeometry::validate() const {
  auto fail = [this](const std::string& what) { throw ConfigError("sensor '" + name + "': " + what); };
  if (width < 8 || width > 16384) fail("width must be in [8, 16384], got " + std::to_string(width));
  if (height < 2 || height > 1024) fail("height must be in [2, 1024], got " + std::to_string(height));
  if (!(fov_up_deg > fov_down_deg)) fail("fov_up_deg must be greater than fov_down_deg");
  if (!(fov_up_deg <= 90.0 && fov_down_deg >= -90.0)) fail("field of view must lie in [-90, 90] deg");
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) fail("need 0 <= min_range_m < max_range_m");
  if (!std::isfinite(max_range_m)) fail("max_range_m must be finite");
}

SensorGeometry SensorGeometry::preset(const std::string& name) {
  for (const Preset& p : kPresets) {
    if (name == p.name) {
      SensorGeometry g;
      g.name = p.name;
      g.width = p.width;
      g.height = p.height;
      g.fov_up_deg = p.up;
      g.fov_down_deg = p.down;
      g.min_range_m = p.min_r;
      g.max_range_m = p.max_r;
      return g;
    }
  }
  std::string known;
  for (const std::string& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError("unknown sensor preset '" + name + "' (known: " + known + ")");
}

std::vector<std::string> SensorGeometry::presetNames() {
  std::vector<std::string> out;
  for (const Preset& p : kPresets) out.emplace_back(p.name);
  return out;
}

}  // namespace suma
