#pragma once
// The odometry process's LCM side as a library class (`suma odometry` runs the pipeline over it):
// receives scan_t (SUMA_SCAN) and scan_end_t (SUMA_SCAN_END), hands out the scan to process next,
// publishes every processed scan's pose (pose_t on SUMA_ODOMETRY_POSE, scan_id = the driver's seq)
// and acknowledges the stream (scan_ack_t on SUMA_SCAN_ACK), and a status_t (SUMA_STATUS) about
// every second. The pipeline itself is the caller's (this class needs no GPU).
//
// Live (default): the newest scan received replaces one still waiting, which is dropped and
// counted (scans_dropped), so the odometry falls behind by at most one scan; seqs that never
// arrived are counted too (scans_lost). Lossless (with a driver in --lossless mode): every scan in
// seq order; scans ahead of a gap wait (at most max_buffered; beyond, the newest are dropped and
// the driver resends them), duplicates (resends) are counted and acknowledged again.
//
// A message that is no scan_t (wrong type, truncated, lengths the bytes cannot hold) or one that
// decodes but cannot be a scan (inconsistent sizes, non-finite points, negative seq) is counted
// (decode_errors / invalid_messages), reported once per kind through on_warning, kept as the
// status's last_error, and dropped; nothing stops the node.
//
// Live, a seq below the newest one means the driver restarted (its seqs start at 0 again): the new
// stream is taken (stream_restarts). While no scan has come for silence_warning_s, the status says
// that the node waits for the driver (last_error, since_last_scan_ms).
//
// The end: scan_end_t announces the last seq; once every scan up to it is done (lossless) or
// nothing waits any more (live), ended() is true and the acknowledgement carries
// end_of_stream = 1 (repeated whenever scan_end_t comes again).
//
// Threads: the LCM handlers run in the thread that calls lcm.handle*(); next(), done(), poll()
// and the getters from any other thread (one mutex, a condition variable).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <lcm/lcm-cpp.hpp>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/status_t.hpp"

namespace suma::deploy {

struct OdometryNodeOptions {
  bool lossless = false;
  std::size_t max_buffered = 64;  ///< lossless: scans held ahead of a gap
  std::string process_name = "odometry";
  double status_period_s = 1.0;
  double silence_warning_s = 2.0;
  std::string frame = "world";
  std::string child_frame = "velodyne";
  /// The map stream for viewers (map_points_t on SUMA_MAP_POINTS): at most one message per period
  /// (scan time), each at most max_points points of the scan in the map frame; 0 points: none.
  double map_stream_period_s = 0.25;
  std::size_t map_stream_max_points = 3000;
  /// Where the map stream's points come from when a message is due (called on done()'s thread,
  /// after the pose went out): the map-frame points the map gained since the previous call (suma
  /// odometry: the surfels created since, SurfelMap::createdSince). Unset: the scan's own points
  /// at its pose.
  std::function<std::vector<Eigen::Vector3f>()> map_source;
  /// With a map source, the scan's own points travel too (the viewers' current scan), at most this many.
  std::size_t map_stream_max_scan_points = 2000;
  /// Called once per kind of bad message (and for other first-time warnings), from the handler thread.
  std::function<void(const std::string&)> on_warning;
  /// Test hook: called for every valid scan received; true drops it (as a lost packet).
  std::function<bool(std::int64_t seq)> drop_received;
  /// Test hook: called for every valid gnss_t received (its utime); true drops it (a lost packet).
  std::function<bool(std::int64_t utime)> drop_gnss;
};

struct OdometryNodeStats {
  std::uint64_t scans_received = 0;    ///< scan_t decoded and valid (duplicates included)
  std::uint64_t scans_processed = 0;   ///< done() calls
  std::uint64_t map_messages = 0;      ///< map_points_t published
  double map_stream_ms = 0.0;          ///< building them (map_source, decimation, encoding), summed
  std::uint64_t scans_dropped = 0;     ///< live: superseded by a newer scan before processing
  std::uint64_t scans_lost = 0;        ///< live: seqs that never arrived (gaps, and those before the first)
  std::uint64_t scans_duplicate = 0;   ///< seq already done or waiting (a resend)
  std::uint64_t scans_overflow = 0;    ///< lossless: dropped, the buffer ahead of a gap was full
  std::uint64_t decode_errors = 0;     ///< undecodable messages on SUMA_SCAN / SUMA_SCAN_END
  std::uint64_t invalid_messages = 0;  ///< decoded, but not a valid scan
  std::uint64_t gnss_received = 0;     ///< gnss_t decoded and valid (repeats of a utime included)
  std::uint64_t gnss_invalid = 0;      ///< decoded, but no fix a receiver could send (ipc::fromMessage)
  std::uint64_t stream_restarts = 0;   ///< live: a seq below the newest (the driver restarted)
  std::int64_t acked_seq = -1;         ///< every seq up to this one is done
  std::int64_t newest_seq = -1;        ///< highest seq received
  bool end_seen = false;
  std::int64_t end_last_seq = -1;
  double lag_s = 0.0;  ///< newest received scan time - last processed scan time
};

/// pose_t.status of a scan's tracking result: 0 tracking (initialised too), 1 degenerate, 2 lost
/// or skipped, 3 recovered by the frame-to-frame fallback.
std::int8_t poseStatusCode(pipeline::TrackingStatus s);

/// A scan to process, as it arrived.
struct IncomingScan {
  std::int64_t seq = 0;
  std::int64_t utime = 0;
  Scan scan;
  std::chrono::steady_clock::time_point received;
};

class OdometryNode {
 public:
  OdometryNode(lcm::LCM& lcm, const OdometryNodeOptions& options = {});
  ~OdometryNode();
  OdometryNode(const OdometryNode&) = delete;
  OdometryNode& operator=(const OdometryNode&) = delete;

  /// The next scan to process, waiting at most timeout_s; nullopt when none came (or ended()).
  std::optional<IncomingScan> next(double timeout_s);
  /// A scan taken with next() is through the pipeline: pose_t (status 0 tracking, 1 degenerate,
  /// 2 lost, 3 recovered) and the acknowledgement go out.
  void done(const IncomingScan& scan, const Eigen::Isometry3d& T_world_sensor, int status);
  /// scan_end_t seen and nothing left to process.
  bool ended() const;
  /// Publishes the status (and the acknowledgement again) when due.
  void poll();

  /// Counters of others (the graph link's) appended to the status, and the graph revision.
  void setExtraStatus(std::function<std::vector<std::pair<std::string, std::int64_t>>()> counters,
                      std::function<std::int64_t()> revision);
  /// A warning of the caller's (e.g. a scan the pipeline refused): counted in the status as
  /// last_error, reported once per `kind` through on_warning.
  void warn(const std::string& kind, const std::string& what);

  OdometryNodeStats stats() const;
  /// The GNSS fixes received so far, in time order, one per utime (a repeat replaces the earlier),
  /// for the georeferenced outputs; and the calibration they carried (the latest), nullopt where none.
  std::vector<GnssFix> gnssFixes() const;
  std::optional<Eigen::Isometry3d> gnssCalibration() const;
  /// For the graph process's online GNSS factors (decision 104): the fixes received and not taken
  /// yet whose time is <= t_s, in time order, and from then on taken. A fix that arrives after its
  /// time passed (a lossless resend) is taken by the next call; a repeat of a utime already taken is
  /// not taken again. O(fixes taken).
  std::vector<GnssFix> takeFixesUpTo(double t_s);
  /// Every fix not taken yet (the end of a run).
  std::vector<GnssFix> takeAllFixes();
  status_t status() const;
  std::string lastError() const;

 private:
  void onScan(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onEnd(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onGnss(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void warnLocked(const std::string& kind, const std::string& what);
  void publishAckLocked();
  /// map_points_t of `in` at T when the period has passed (the caller's thread, after the pose).
  void publishMapPoints(const IncomingScan& in, const Eigen::Isometry3d& T);
  bool endedLocked() const;
  status_t statusLocked() const;

  lcm::LCM& lcm_;
  OdometryNodeOptions options_;
  std::vector<lcm::Subscription*> subs_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::int64_t, IncomingScan> waiting_;  // live: at most one
  std::int64_t next_expected_ = 0;                // lossless: the seq to process next
  bool busy_ = false;                             // a scan was taken and is not done yet
  std::int64_t last_done_utime_ = 0;
  std::optional<std::int64_t> last_map_utime_;  ///< of the last map_points_t (done() only)
  std::int64_t newest_utime_ = 0;
  std::set<std::string> warned_;
  OdometryNodeStats stats_;
  std::map<std::int64_t, GnssFix> fixes_;    // by utime
  std::map<std::int64_t, GnssFix> untaken_;  // by utime: received, not taken by takeFixesUpTo
  std::set<std::int64_t> taken_;             // utimes taken
  std::int64_t end_num_fixes_ = 0;           // the end's num_fixes: lossless waits for them
  std::optional<Eigen::Isometry3d> T_sensor_gnss_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_status_{};
  std::chrono::steady_clock::time_point last_scan_ = std::chrono::steady_clock::now();
  std::function<std::vector<std::pair<std::string, std::int64_t>>()> extra_counters_;
  std::function<std::int64_t()> extra_revision_;
};

}  // namespace suma::deploy
