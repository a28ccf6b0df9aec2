#pragma once
// The odometry's side of the pose-graph seam over LCM: a pipeline::PoseGraphLink whose optimiser is
// another process (deploy::GraphNode, `suma graph`).
//
// addPose publishes pose_t (SUMA_ODOMETRY_POSE, for every consumer) and remembers the estimate;
// addEdge numbers the edge (seq 0, 1, ...), publishes it (SUMA_GRAPH_EDGE) and keeps it until the
// optimiser acknowledges it as journaled (edge_ack_t on SUMA_GRAPH_ACK). Unacknowledged edges are
// resent when the oldest has waited resend_timeout_s (poll()), and at once when the optimiser asks
// (resend = 1: it restarted, or it saw a gap). takeCorrections() applies the newest
// corrected_poses_t (SUMA_GRAPH_POSES) whose revision is above the last applied (older ones are
// stale: counted, ignored) with BackgroundOptimiser's semantics: the poses it names are replaced,
// the later ones it cannot know yet are carried along rigidly with its last one, and every pose
// is returned, so the caller's frame changes exactly there, as with the in-process link.
//
// GNSS (decision 104): addFixes() queues fixes that ride on the next edge sent (the optimiser adds
// them before that edge, as the in-process pipeline hands fixes to its graph between scans);
// sendFixes() sends the rest in a FIXES entry at the end of a run. Every edge carries the scan
// times of its poses (addPose's), which the optimiser pairs with the fixes.
//
// Threads: the pipeline calls addPose/addEdge/takeCorrections/poll, the LCM handlers run in the
// thread that calls lcm.handle*(); one mutex.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "suma/ipc/graph_codec.hpp"
#include "suma/pipeline/pose_graph_link.hpp"

namespace suma::deploy {

struct LcmGraphLinkOptions {
  double resend_timeout_s = 1.0;  ///< resend unacknowledged edges older than this
  std::string frame = "world";
  std::string child_frame = "velodyne";
  bool publish_poses = true;  ///< pose_t per addPose
  /// Test hook: called once per edge on its first send; true drops that send (as a lost packet).
  std::function<bool(std::int64_t seq)> drop_first_send;
};

struct LcmGraphLinkStats {
  std::uint64_t edges_sent = 0;  ///< first sends (dropped ones included)
  std::uint64_t loop_edges_sent = 0;
  std::uint64_t edges_resent = 0;
  std::uint64_t fixes_sent = 0;  ///< GNSS fixes carried by edges and FIXES entries (first sends)
  std::uint64_t edges_dropped_by_hook = 0;
  std::int64_t acked_seq = -1;        ///< highest acknowledged
  std::uint64_t resend_requests = 0;  ///< acknowledgements with resend = 1 received
  std::uint64_t corrections_received = 0;
  std::uint64_t corrections_applied = 0;
  std::uint64_t corrections_stale = 0;
  std::uint64_t corrections_superseded = 0;  ///< newer ones arrived before the caller took them
  std::uint64_t decode_errors = 0;           ///< wrong type or truncated on SUMA_GRAPH_ACK / SUMA_GRAPH_POSES
  std::uint64_t invalid_messages = 0;        ///< decoded, but inconsistent
  std::int64_t revision = 0;                 ///< last applied
};

class LcmGraphLink : public pipeline::PoseGraphLink {
 public:
  explicit LcmGraphLink(lcm::LCM& lcm, const LcmGraphLinkOptions& options = {});
  ~LcmGraphLink() override;
  LcmGraphLink(const LcmGraphLink&) = delete;
  LcmGraphLink& operator=(const LcmGraphLink&) = delete;

  void addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T_world_scan) override;
  void addEdge(const PoseGraphEdge& edge) override;
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override;

  /// GNSS fixes for the optimiser, with the antenna calibration (nullopt: unknown); they ride on the
  /// next edge sent.
  void addFixes(const std::vector<GnssFix>& fixes, const std::optional<Eigen::Isometry3d>& T_sensor_gnss);
  /// Sends a FIXES entry with the fixes queued (none: an empty one) and returns its seq: the end of a
  /// run, which then waits until correctionsEdgeSeq() reaches it (the optimiser's answer).
  std::int64_t sendFixes();
  /// Resends unacknowledged edges that waited resend_timeout_s. Returns how many it resent.
  std::size_t poll();
  std::size_t unacknowledged() const;
  /// Seq of the last loop edge sent (-1: none), and the edge_seq of the newest corrections received
  /// (-1: none): the end of a run waits until the second reaches the first.
  std::int64_t lastLoopSeq() const;
  std::int64_t correctionsEdgeSeq() const;
  LcmGraphLinkStats stats() const;
  std::string lastError() const;

 private:
  struct Pending {
    std::vector<std::uint8_t> bytes;  // the encoded message, resent as it is
    std::chrono::steady_clock::time_point sent;
  };
  void onAck(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onCorrections(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  std::size_t resendLocked(bool all);
  void sendLocked(ipc::WireEdge& w);

  lcm::LCM& lcm_;
  LcmGraphLinkOptions options_;
  mutable std::mutex mutex_;
  std::vector<lcm::Subscription*> subs_;
  std::int64_t next_seq_ = 0;
  std::map<std::int64_t, Pending> unacked_;
  std::unordered_map<std::uint32_t, std::size_t> index_;
  std::vector<std::uint32_t> order_;
  std::vector<Eigen::Isometry3d> estimates_;
  std::vector<double> times_;          // addPose's timestamp_s, per pose
  std::vector<GnssFix> queued_fixes_;  // for the next edge
  std::optional<Eigen::Isometry3d> T_sensor_gnss_;
  std::optional<ipc::Corrections> latest_;  // newest received, not taken yet
  std::int64_t received_revision_ = 0;
  std::int64_t last_loop_seq_ = -1;
  std::int64_t corrections_edge_seq_ = -1;
  LcmGraphLinkStats stats_;
  std::string last_error_;
};

}  // namespace suma::deploy
