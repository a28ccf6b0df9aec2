#pragma once
// The live side of the viewer: a deployment's LCM messages (docs/deployment.md) gathered into what
// the window draws. Subscribes the odometry's poses (SUMA_ODOMETRY_POSE), every process's status
// (SUMA_STATUS), the optimiser's corrections (SUMA_GRAPH_POSES), the odometry's decimated map
// stream (SUMA_MAP_POINTS) and the loop edges of the edge stream (SUMA_GRAPH_EDGE, the loop closer's
// confirmed loops as the odometry sends them to the graph); it only listens, it never
// publishes, so it cannot change the deployment. Works on any LCM URL, a `file://` log included
// (a recorded stream, replayed). No MRPT here.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "suma/viewer/run_data.hpp"

namespace suma::viewer {

struct LiveState {
  std::map<std::int64_t, Eigen::Vector3d> positions;  ///< by scan id (the odometry's, or corrected)
  std::map<std::int64_t, int> status;                 ///< pose_t.status by scan id
  std::size_t poses = 0, statuses = 0, corrections = 0, bad_messages = 0;
  std::int64_t revision = 0;                ///< the newest corrected_poses_t applied
  double hz = 0.0;                          ///< from the poses' utime over the last 20 poses
  std::string odometry_status;              ///< the odometry's last status_t, one line
  std::vector<Eigen::Vector3f> map_points;  ///< the map stream (SUMA_MAP_POINTS), the newest kept
  std::vector<std::uint32_t> map_scans;     ///< the scan id of each map point
  std::size_t map_messages = 0;
  /// The newest map_points_t's points (the current scan, decimated), highlighted in the window.
  std::vector<Eigen::Vector3f> current_scan;
  std::int64_t current_scan_id = -1;
  /// Loop edges (from scan id, to scan id) in the order they came, each once (resends dropped).
  std::vector<std::pair<std::int64_t, std::int64_t>> loops;
};

/// What the window draws of the live state: the trajectory in scan-id order with its status, the
/// loop edges between the poses they join (confirmed: only confirmed loops become edges), the
/// current scan. The map is the caller's (it is rebuilt at most once a second).
void liveToRun(const LiveState& live, RunData& run);

class LiveFeed {
 public:
  /// Opens `lcm_url` ("" = LCM's default); throws suma::Error naming it when LCM cannot. Keeps at
  /// most `max_map_points` of the map stream (the oldest go first).
  explicit LiveFeed(const std::string& lcm_url, std::size_t max_map_points = 600000);
  ~LiveFeed();
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  /// Handles the messages that arrive within `timeout_ms`; true when at least one came.
  /// False at the end of a log file (see ended()).
  bool poll(int timeout_ms);
  bool ended() const { return ended_; }
  /// A copy of what has arrived so far.
  LiveState state() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool ended_ = false;
};

}  // namespace suma::viewer
