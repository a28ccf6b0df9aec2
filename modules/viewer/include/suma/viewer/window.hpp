#pragma once
// The MRPT window on a finished run (CDisplayWindow3D): map, trajectory, ground truth, loops, status
// marks, an overlay with the run's numbers and the keys; replay scan by scan; follow or orbit.
#include <atomic>
#include <cstddef>
#include <string>

#include "suma/viewer/live_feed.hpp"
#include "suma/viewer/run_data.hpp"

namespace suma::viewer {

/// The keys, one per line, as `--help` and the overlay list them.
const char* keyHelp();

struct WindowOptions {
  int width = 1280, height = 800;
  std::string keys;  ///< keys to press, one every `key_interval_frames` frames (tests, demos)
  int key_interval_frames = 10;
  double close_after_s = 0.0;  ///< close after this long (0: when the window is closed or on q)
  bool replay = false;         ///< grow the trajectory from the first scan at replay_hz
  double replay_hz = 20.0;
  /// Live: draw what this feed receives (poses, corrections, status) instead of (on top of) the
  /// run; the camera follows the vehicle. Not owned.
  LiveFeed* live = nullptr;
};

struct WindowResult {
  std::size_t frames = 0;      ///< frames the window rendered (counted inside MRPT's render)
  std::size_t keys = 0;        ///< keys handled
  std::string reason;          ///< why it closed: "closed", "quit key", "signal", "time"
  std::size_t live_poses = 0;  ///< live: poses received
};

/// Opens the window (needs a display: X or Xvfb) and runs until closed, `q`, `stop` or the time.
/// Every handled key is reported through `log` (one line each) when it is set.
WindowResult runWindow(RunData run, const WindowOptions& options, const std::atomic<bool>& stop,
                       void (*log)(const std::string&) = nullptr);

}  // namespace suma::viewer
