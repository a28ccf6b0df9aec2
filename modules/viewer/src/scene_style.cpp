#include "suma/viewer/scene_style.hpp"

#include <algorithm>
#include <cmath>

namespace suma::viewer {

const char* toString(MapColouring c) {
  switch (c) {
    case MapColouring::Height:
      return "height";
    case MapColouring::Normal:
      return "normal";
    case MapColouring::Age:
      return "age";
  }
  return "?";
}

MapColouring next(MapColouring c) {
  switch (c) {
    case MapColouring::Height:
      return MapColouring::Normal;
    case MapColouring::Normal:
      return MapColouring::Age;
    case MapColouring::Age:
      return MapColouring::Height;
  }
  return MapColouring::Height;
}

Rgb statusColour(ScanStatus s) {
  switch (s) {
    case ScanStatus::Degenerate:
      return {240, 200, 0};
    case ScanStatus::FrameToFrame:
      return {255, 120, 0};
    case ScanStatus::Lost:
      return {200, 0, 200};
    case ScanStatus::Tracking:
    case ScanStatus::Other:
      break;
  }
  return kTrajectoryColour;
}

Rgb heightRamp(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  // three stops: (30, 40, 110) -> (40, 140, 150) -> (200, 215, 190)
  const double a[3] = {30, 40, 110}, b[3] = {40, 140, 150}, c[3] = {200, 215, 190};
  Rgb out{};
  for (int k = 0; k < 3; ++k) {
    const double v = t < 0.5 ? a[k] + (b[k] - a[k]) * (t / 0.5) : b[k] + (c[k] - b[k]) * ((t - 0.5) / 0.5);
    out[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(v));
  }
  return out;
}

}  // namespace suma::viewer
