#pragma once
// The driver shim as a library class (`suma driver` is a thin main over it): every scan of an
// offline source (io::ScanSource: KITTI odometry, KITTI raw, MRPT rawlogs) as scan_t on SUMA_SCAN,
// the source's GNSS fixes as gnss_t on SUMA_GNSS (interleaved by time: every fix up to a scan's
// time goes out before that scan), a status_t on SUMA_STATUS about every second, and at the end a
// scan_end_t on SUMA_SCAN_END.
//
// Pacing, one of:
// - rate R > 0: scan i goes out at start + (t_i - t_0) / R (R = 1: the recording's timestamps); the
//   driver never waits for anyone (a live sensor does not);
// - rate 0: as fast as it can read;
// - lossless: at most `window` scans unacknowledged (scan_ack_t on SUMA_SCAN_ACK, the odometry's
//   highest contiguous seq done); the driver waits for room, and resends the unacknowledged scans
//   (the same bytes) when the acknowledgement has not moved for resend_timeout_s, so a lost
//   fragment of a 2 MB scan costs a resend, never a scan.
//
// Latency: the driver subscribes pose_t (SUMA_ODOMETRY_POSE) and keeps, per scan, the time from
// its publish to the arrival of the pose with that scan_id (status: latency_p50_us, latency_p95_us).
//
// Resume (lossless, offline sources): a driver restarted while the odometry runs on learns from the
// odometry's acknowledgement which scans it holds and goes on after them, with the same seqs (an
// offline source gives the same scans in the same order); the fixes up to there go out again (the
// odometry keeps one per utime), so that the end's fix count holds.
//
// The end: scan_end_t (last seq) every 0.2 s until the odometry answers end_of_stream = 1 or
// end_timeout_s passes (lossless: counted from the last acknowledgement's progress).
//
// Threads: run() blocks; the LCM handler (scan_ack_t) runs in whichever thread calls
// lcm.handle*() (the caller runs one); stop() may be called from any thread or a signal handler's
// flag check (it only sets an atomic).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "suma/gnss_t.hpp"
#include "suma/io/live_source.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/status_t.hpp"

namespace suma::deploy {

struct DriverNodeOptions {
  double rate = 1.0;  ///< multiple of the recording's rate; 0: as fast as possible (ignored when lossless)
  bool lossless = false;
  std::size_t window = 4;  ///< lossless: scans in flight, unacknowledged
  /// Lossless, offline sources: before the first scan, wait at most this long for the odometry's
  /// acknowledgement (it sends one every status period); when it already holds scans 0..N (a
  /// restarted driver: the odometry went on), publish from N + 1 instead of sending N + 1 scans it
  /// would drop as duplicates (decision 109). 0: never wait, start at 0.
  double resume_wait_s = 1.5;
  double resend_timeout_s = 2.0;  ///< lossless: resend when the acknowledgement has not moved for this long
  double end_timeout_s = 30.0;    ///< how long to repeat scan_end_t without an answer
  std::size_t max_scans = 0;      ///< 0: all
  std::string sensor;             ///< scan_t.sensor; empty: the source's label
  std::string frame = "velodyne";
  std::string process_name = "driver";
  double status_period_s = 1.0;
  bool publish_gnss = true;
};

/// Latencies of a run in bounded memory, however long it runs (a live driver runs for days; the
/// soak, docs/reliability.md, found the former vector of every latency growing 8 bytes per pose):
/// the last 100 for the status, and a histogram of 1 %-wide logarithmic bins from 0.01 ms to
/// 100 s (1,621 bins, 13 KB) for the run's quantiles, within 1 %.
class LatencyRecord {
 public:
  LatencyRecord();
  void add(double ms);
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }
  /// The p-quantile over the run (the value at rank p x (count - 1) of the sorted latencies) to
  /// within one bin (1 %), clamped to the run's extremes; 0 when empty.
  double quantile(double p) const;
  /// The last (at most) 100 latencies, oldest first.
  std::vector<double> recent() const;

 private:
  static constexpr std::size_t kRecent = 100;
  std::vector<std::uint64_t> bins_;
  std::vector<double> recent_;  // ring of kRecent
  std::size_t next_ = 0;
  std::uint64_t count_ = 0;
  double min_ = 0.0, max_ = 0.0;
};

struct DriverNodeStats {
  std::uint64_t scans_published = 0;   ///< first sends
  std::uint64_t scans_resent = 0;      ///< lossless resends
  std::uint64_t scans_unreadable = 0;  ///< the source threw InputError for them (skipped, not sent)
  std::uint64_t gnss_published = 0;
  std::uint64_t gnss_resends = 0;  ///< lossless: rounds of resending the fixes at the end
  std::uint64_t acks_received = 0;
  std::uint64_t decode_errors = 0;  ///< undecodable messages on SUMA_SCAN_ACK
  std::uint64_t late_scans = 0;     ///< rate mode: published more than 0.1 s after their due time
  std::uint64_t waits = 0;          ///< lossless: times the window was full
  std::uint64_t scans_resumed = 0;  ///< lossless: scans the odometry held already at the start (not sent)
  std::int64_t acked_seq = -1;
  bool end_acknowledged = false;
  std::uint64_t bytes_published = 0;
  std::uint64_t gnss_rejected = 0;                        ///< live sources: fixes not published
  std::map<std::string, std::uint64_t> gnss_rejected_by;  ///< ... by reason
  /// Publish of scan seq -> arrival of the odometry's pose_t with scan_id = seq, milliseconds (the
  /// end-to-end latency of the deployment as the driver sees it).
  LatencyRecord latency;
};

class DriverNode {
 public:
  DriverNode(lcm::LCM& lcm, const DriverNodeOptions& options);
  ~DriverNode();
  DriverNode(const DriverNode&) = delete;
  DriverNode& operator=(const DriverNode&) = delete;

  /// Publishes the source as described above; returns when it is exhausted (or stop()) and the end
  /// was announced. Throws what the source throws other than InputError (a bad scan is skipped,
  /// counted and logged in the status's last_error).
  void run(const io::ScanSource& source);
  /// Publishes what live sources deliver (MRPT's Velodyne and NMEA drivers: modules/hwdrivers), as
  /// it comes: every scan as scan_t, every usable fix as gnss_t; rejected fixes are counted by
  /// reason (status: gnss_rejected, last_error names the latest reason). The sensor paces; rate and
  /// max_scans are not used, lossless holds a source back only where it canWait() (a file). Returns
  /// when every source has ended (files) or on stop(), after the end was announced. `counters`,
  /// called from this thread at each status, adds the sources' own counters to the status.
  void runLive(const std::vector<io::LiveSource*>& sources, const std::string& sensor,
               const std::function<std::vector<std::pair<std::string, std::int64_t>>()>& counters = {});
  void stop() { stop_ = true; }

  DriverNodeStats stats() const;
  status_t status() const;
  std::string lastError() const;

 private:
  struct InFlight {
    std::int64_t seq;
    std::vector<std::uint8_t> bytes;
  };
  void onAck(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void onPose(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void publishStatusIfDue(bool force = false);
  /// Lossless: waits until fewer than `limit` scans are in flight, resending on timeout.
  bool waitForWindow(std::size_t limit);
  /// Lossless: the first scan to publish, after those the odometry acknowledges already.
  std::size_t resumeAfter(std::size_t n);
  /// scan_end_t until acknowledged; lossless: `fixes` (those published) again while the odometry
  /// holds fewer than were published.
  void announceEnd(std::int64_t last_seq, const std::vector<gnss_t>& fixes);
  /// Encodes and publishes one scan with the next seq (kept for resending when lossless).
  std::int64_t publishScan(const Scan& scan);
  /// Publishes one fix; returns the message (lossless: kept for the end's resends).
  gnss_t publishFix(const GnssFix& fix, const std::optional<Eigen::Isometry3d>& T_sensor_gnss = std::nullopt);

  lcm::LCM& lcm_;
  DriverNodeOptions options_;
  lcm::Subscription* sub_ = nullptr;
  lcm::Subscription* pose_sub_ = nullptr;
  std::map<std::int64_t, std::chrono::steady_clock::time_point> published_at_;  // seq -> publish time
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<InFlight> in_flight_;
  std::chrono::steady_clock::time_point last_progress_{};
  std::chrono::steady_clock::time_point last_status_{};
  DriverNodeStats stats_;
  std::string last_error_;
  std::string sensor_;
  std::int64_t next_seq_ = 0;
  double lag_s_ = 0.0;               ///< rate mode: how late the last scan went out
  std::int64_t odometry_fixes_ = 0;  ///< the odometry's fixes_received (its acks)
  std::vector<std::pair<std::string, std::int64_t>> extra_counters_;  ///< the live sources'
};

}  // namespace suma::deploy
