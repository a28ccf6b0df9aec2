#pragma once
// The graph-optimiser process as a library class (`suma graph` is a thin main over it).
//
// Subscribes the edge stream (pose_graph_edge_t on SUMA_GRAPH_EDGE), applies edges strictly in
// seq order (later ones wait in a bounded buffer, earlier ones are duplicates), writes each to the
// journal and makes it durable BEFORE it acknowledges it (edge_ack_t on SUMA_GRAPH_ACK: the highest
// contiguous seq journaled), feeds the optimiser exactly as the in-process pipeline::OptimiserLink
// does (the same information calibration, an optimisation per loop edge), and publishes every
// optimisation's corrected poses (corrected_poses_t on SUMA_GRAPH_POSES) with a revision that
// increases strictly, across restarts too (revisions are journaled). Every second: a status_t
// (SUMA_STATUS) and the acknowledgement again, so a sender that missed one learns it.
//
// Poses: the first pose of the graph is anchored at the edge's from_pose; every other pose enters
// with the odometry edge that reaches it, chained from its predecessor's estimate in the node's
// own frame (which changes when it takes an optimisation's result), so that the odometry's late
// application of corrections can never mix two frames in the graph.
//
// GNSS (decision 104): an edge's fixes are added to the link before the edge (the calibration from
// the first fix that carries one), the poses with their scan times; the link switches its GNSS
// factors on at the first fix (gnss_from_first_fix), so a run without fixes is optimised as before.
// From then on the node takes the link's corrections right after each edge (the link hands them out
// only at its updates), so that the poses it chains, and a journal's replay, are the same whatever
// the threads' timing. A FIXES entry: its fixes in, an update at once, that optimisation waited
// for and published (edge_seq >= the entry's seq: the odometry's end waits for it).
//
// Start: the journal is replayed (a torn last record dropped and counted), and the node announces
// what it has (edge_ack_t with resend = 1), so the sender resends the rest.
//
// Threads: the LCM handlers run in whatever thread calls lcm.handle*(); poll() and the getters
// may be called from any thread (one mutex).
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>
#include <lcm/lcm-cpp.hpp>

#include "suma/deploy/edge_journal.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/pipeline/optimiser_link.hpp"

namespace suma::deploy {

struct GraphNodeOptions {
  std::string journal_path;
  pipeline::OptimiserLinkOptions optimiser;  ///< as `suma run` uses in process
  std::string process_name = "graph";
  double status_period_s = 1.0;  ///< status_t and the repeated acknowledgement
  /// Edges that arrived ahead of a gap, held until the gap fills; beyond, the newest are dropped
  /// (the sender resends them).
  std::size_t max_out_of_order = 100000;
  /// Least time between two resend requests (edge_ack_t resend = 1) for the same gap.
  double resend_request_period_s = 0.2;
};

struct GraphNodeStats {
  std::uint64_t edges_received = 0;      ///< edge messages decoded (all, duplicates included)
  std::uint64_t edges_journaled = 0;     ///< edges written and made durable in this run
  std::uint64_t edges_replayed = 0;      ///< edges read back from the journal on start
  std::uint64_t edges_duplicate = 0;     ///< seq already journaled
  std::uint64_t edges_out_of_order = 0;  ///< arrived ahead of a gap (buffered)
  std::uint64_t edges_overflow = 0;      ///< dropped: the out-of-order buffer was full
  std::uint64_t edges_rejected = 0;      ///< journaled, but the graph refused them (unknown pose, bad values)
  std::uint64_t decode_errors = 0;       ///< messages that are no pose_graph_edge_t (wrong type, truncated)
  std::uint64_t invalid_messages = 0;    ///< decoded, but not a valid edge (negative seq, NaN, ...)
  std::uint64_t resend_requests = 0;
  std::uint64_t corrections_published = 0;
  std::uint64_t journal_torn_records = 0;  ///< dropped at the journal's end on start
  std::uint64_t journal_torn_bytes = 0;
  std::uint64_t fixes_entries = 0;  ///< FIXES entries applied (replayed ones included)
};

class GraphNode {
 public:
  /// Replays the journal, subscribes, announces. Throws suma::Error for an unusable journal.
  GraphNode(lcm::LCM& lcm, const GraphNodeOptions& options);
  ~GraphNode();
  GraphNode(const GraphNode&) = delete;
  GraphNode& operator=(const GraphNode&) = delete;

  /// Publishes a finished optimisation (if any) and, when due, the status and the acknowledgement.
  /// Never blocks on the optimiser. Returns true when it published corrections.
  bool poll();
  /// Waits for the optimiser, runs one more optimisation over everything and publishes it (the end
  /// of a run, and a restart's first answer in tests).
  void finish();

  std::int64_t ackedSeq() const;  ///< highest contiguous seq journaled, -1: none
  std::int64_t revision() const;  ///< of the last corrections published, 0: none
  GraphNodeStats stats() const;
  std::string lastError() const;
  /// The journaled edges in seq order, as received: read back from the journal (the node keeps no
  /// copy of its own; the optimiser's graph holds the edges it optimises: decision 99).
  std::vector<ipc::WireEdge> edges() const;
  std::size_t numPoses() const;
  /// The node's current estimates (its own frame), in insertion order.
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> poses() const;
  /// What the online GNSS factors did (all zero while no fix came).
  pipeline::OnlineGnssStats gnssStats() const;
  /// The online GNSS factors' estimate of the map-to-ENU frame (of the last update), if any.
  std::optional<geo::Georeference> gnssGeoreference() const;
  /// The status message the node would publish now.
  status_t status() const;

 private:
  enum Record : std::uint8_t { kEdgeRecord = 1, kRevisionRecord = 2 };
  void onEdge(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void applyLocked(const ipc::WireEdge& w);
  void setPoseLocked(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T);
  /// Takes the link's corrections into the estimates and holds them for the next publication;
  /// `force`: the current estimates when the link has none (a FIXES entry is always answered).
  void holdCorrectionsLocked(bool force);
  bool publishCorrectionsLocked();
  void publishAckLocked(bool resend);
  status_t statusLocked() const;
  void errorLocked(const std::string& what);

  lcm::LCM& lcm_;
  GraphNodeOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<pipeline::OptimiserLink> link_;
  std::unique_ptr<EdgeJournal> journal_;
  lcm::Subscription* sub_ = nullptr;
  std::int64_t next_seq_ = 0;
  std::int64_t revision_ = 0;
  std::map<std::int64_t, std::vector<std::uint8_t>> pending_;  // seq -> encoded message
  std::unordered_map<std::uint32_t, std::size_t> index_;
  std::vector<std::uint32_t> order_;
  std::vector<Eigen::Isometry3d> estimates_;
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> held_;  // taken from the link, not published
  bool calibrated_ = false;  // the GNSS calibration was given to the link
  GraphNodeStats stats_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_status_{}, last_resend_request_{};
  std::int64_t last_resend_acked_ = -2;  // acked_seq of the last resend request
  double lag_s_ = 0.0;                   // journal time - utime of the last edge journaled
};

}  // namespace suma::deploy
