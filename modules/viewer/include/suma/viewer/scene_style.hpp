#pragma once
// What the viewer draws and in which colours (shared by the offscreen picture, the window and the
// tests that look for the trajectory's colour in a picture). No MRPT here.
#include <array>
#include <cstdint>

#include "suma/viewer/run_data.hpp"

namespace suma::viewer {

using Rgb = std::array<std::uint8_t, 3>;

/// The map's colouring: by height (default), by normal direction, by age (the scan that made it).
enum class MapColouring { Height, Normal, Age };
const char* toString(MapColouring c);
MapColouring next(MapColouring c);

inline constexpr Rgb kTrajectoryColour = {230, 20, 20};      ///< the estimate: red, nowhere in the map ramp
inline constexpr Rgb kGroundTruthColour = {40, 200, 60};     ///< green
inline constexpr Rgb kLoopConfirmedColour = {20, 110, 255};  ///< confirmed loop edges: blue
inline constexpr Rgb kLoopRejectedColour = {255, 150, 0};    ///< rejected candidates: orange
inline constexpr Rgb kCurrentScanColour = {255, 255, 255};   ///< live: the newest scan's points, white
inline constexpr Rgb kBackground = {250, 250, 250};

/// Per-scan status marks on the trajectory (tracking scans get none).
Rgb statusColour(ScanStatus s);

/// The map's height ramp (dark blue -> teal -> light grey-green) at t in [0, 1]: no red in it, so
/// a test can tell the trajectory from the map.
Rgb heightRamp(double t);

/// A colour byte as a float in [0, 1].
inline float unitColour(std::uint8_t v) { return static_cast<float>(v) / 255.0f; }

struct SceneOptions {
  MapColouring colouring = MapColouring::Height;
  bool show_ground_truth = true;
  bool show_loops = true;
  float map_point_size = 2.0f;
  float trajectory_point_size = 5.0f;
  /// Draw the trajectory and the scans up to this one, that one marked by a white dot (the window;
  /// replay); all, unmarked, when negative (the picture).
  long last_scan = -1;
};

}  // namespace suma::viewer
