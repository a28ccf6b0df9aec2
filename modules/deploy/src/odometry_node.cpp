#include "suma/deploy/odometry_node.hpp"

#include <algorithm>
#include <limits>

#include <unistd.h>

#include "suma/core/errors.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "wall_clock.hpp"

namespace suma::deploy {

std::int8_t poseStatusCode(pipeline::TrackingStatus s) {
  switch (s) {
    case pipeline::TrackingStatus::Degenerate:
      return 1;
    case pipeline::TrackingStatus::Lost:
    case pipeline::TrackingStatus::Skipped:
      return 2;
    case pipeline::TrackingStatus::RecoveredFrameToFrame:
      return 3;
    default:
      return 0;
  }
}

namespace {

using Clock = std::chrono::steady_clock;
using detail::nowUtime;

}  // namespace

OdometryNode::OdometryNode(lcm::LCM& lcm, const OdometryNodeOptions& options) : lcm_(lcm), options_(options) {
  if (!lcm.good()) throw Error("odometry: the LCM instance is not usable (bad URL or no multicast route?)");
  subs_.push_back(lcm_.subscribe(ipc::kScanChannel, &OdometryNode::onScan, this));
  subs_.push_back(lcm_.subscribe(ipc::kScanEndChannel, &OdometryNode::onEnd, this));
  subs_.push_back(lcm_.subscribe(ipc::kGnssChannel, &OdometryNode::onGnss, this));
  // Scans are 2 MB: the queue of undispatched messages must not grow without bound while the
  // pipeline is busy (the handler thread keeps up; this bounds the burst).
  for (lcm::Subscription* s : subs_) s->setQueueCapacity(options_.lossless ? 256 : 8);
}

OdometryNode::~OdometryNode() {
  for (lcm::Subscription* s : subs_) lcm_.unsubscribe(s);
}

void OdometryNode::warnLocked(const std::string& kind, const std::string& what) {
  last_error_ = what;
  if (warned_.insert(kind).second && options_.on_warning) options_.on_warning(what);
}

void OdometryNode::warn(const std::string& kind, const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  warnLocked(kind, what);
}

void OdometryNode::onScan(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto msg = ipc::decode<scan_t>(rbuf->data, rbuf->data_size);
  const auto received = Clock::now();
  if (!msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.decode_errors;
    warnLocked("decode " + channel,
               "a message on " + channel + " is no scan_t (wrong type, truncated or inconsistent lengths; " +
                   std::to_string(rbuf->data_size) + " bytes): dropped, counted in decode_errors");
    return;
  }
  IncomingScan in;
  in.seq = msg->seq;
  in.utime = msg->utime;
  in.received = received;
  try {
    if (msg->seq < 0) throw InputError(channel, msg->seq, "scan_t has a negative seq");
    in.scan = ipc::fromMessage(*msg, channel);
  } catch (const InputError& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.invalid_messages;
    warnLocked("invalid " + channel, std::string(e.what()) + ": dropped, counted in invalid_messages");
    return;
  }
  if (options_.drop_received && options_.drop_received(in.seq)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.scans_received;
  last_scan_ = received;
  newest_utime_ = std::max(newest_utime_, in.utime);
  if (options_.lossless) {
    if (in.seq < next_expected_ || waiting_.count(in.seq) != 0) {
      ++stats_.scans_duplicate;
      publishAckLocked();  // the driver resent: our acknowledgement may have been lost
      return;
    }
    if (waiting_.size() >= options_.max_buffered) {
      ++stats_.scans_overflow;
      return;  // the driver resends it
    }
    stats_.newest_seq = std::max(stats_.newest_seq, in.seq);
    waiting_.emplace(in.seq, std::move(in));
  } else {
    if (in.seq <= stats_.newest_seq) {  // live streams are never resent: the driver restarted
      ++stats_.stream_restarts;
      warnLocked("restart " + channel, "scan seq " + std::to_string(in.seq) + " after " +
                                           std::to_string(stats_.newest_seq) +
                                           ": the driver restarted; taking the new stream");
      stats_.scans_dropped += waiting_.size();  // the old stream's scan still waiting
      waiting_.clear();
      stats_.newest_seq = in.seq - 1;
      stats_.acked_seq = in.seq - 1;
      stats_.end_seen = false;
    }
    // The seqs between (from 0 for the first scan: published before this node heard them) never came.
    stats_.scans_lost += static_cast<std::uint64_t>(in.seq - stats_.newest_seq - 1);
    stats_.newest_seq = in.seq;
    for (const auto& [seq, old] : waiting_) {  // the newest wins: the older one is dropped
      ++stats_.scans_dropped;
      stats_.acked_seq = std::max(stats_.acked_seq, seq);
    }
    waiting_.clear();
    waiting_.emplace(in.seq, std::move(in));
  }
  cv_.notify_all();
}

void OdometryNode::onEnd(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto msg = ipc::decode<scan_end_t>(rbuf->data, rbuf->data_size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!msg) {
    ++stats_.decode_errors;
    warnLocked("decode " + channel,
               "a message on " + channel + " is no scan_end_t (wrong type or truncated): dropped, counted");
    return;
  }
  if (msg->last_seq < -1) {
    ++stats_.invalid_messages;
    warnLocked("invalid " + channel, "scan_end_t on " + channel + " has last_seq " +
                                         std::to_string(msg->last_seq) + ": dropped, counted");
    return;
  }
  if (!stats_.end_seen) {
    stats_.end_seen = true;
    stats_.end_last_seq = msg->last_seq;
    end_num_fixes_ = msg->num_fixes;
    // Live: the seqs after the newest received up to the announced last one never came.
    if (!options_.lossless && msg->last_seq > stats_.newest_seq) {
      stats_.scans_lost += static_cast<std::uint64_t>(msg->last_seq - stats_.newest_seq);
    }
  }
  // Repeated while the driver repeats the end; lossless also before we are done, so that the driver
  // learns how many fixes arrived (and resends them when some did not).
  if (endedLocked() || options_.lossless) publishAckLocked();
  cv_.notify_all();
}

void OdometryNode::onGnss(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto msg = ipc::decode<gnss_t>(rbuf->data, rbuf->data_size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!msg) {
    ++stats_.decode_errors;
    warnLocked("decode " + channel,
               "a message on " + channel + " is no gnss_t (wrong type or truncated): dropped, counted");
    return;
  }
  if (options_.drop_gnss && options_.drop_gnss(msg->utime)) return;
  try {
    const GnssFix& f = fixes_[msg->utime] = ipc::fromMessage(*msg, channel);
    if (taken_.count(msg->utime) == 0) untaken_[msg->utime] = f;
    if (const auto T = ipc::sensorFromGnss(*msg)) T_sensor_gnss_ = *T;
  } catch (const InputError& e) {
    ++stats_.gnss_invalid;
    warnLocked("invalid " + channel, std::string(e.what()) + ": dropped, counted");
    return;
  }
  ++stats_.gnss_received;
  if (endedLocked()) publishAckLocked();  // the last resent fix completes the end
  cv_.notify_all();
}

std::vector<GnssFix> OdometryNode::gnssFixes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<GnssFix> out;
  out.reserve(fixes_.size());
  for (const auto& [utime, fix] : fixes_) out.push_back(fix);
  return out;
}

std::vector<GnssFix> OdometryNode::takeFixesUpTo(double t_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<GnssFix> out;
  // By utime, so in time order: a late fix is at the front and goes with the first call after it.
  while (!untaken_.empty() && untaken_.begin()->second.timestamp_s <= t_s) {
    out.push_back(untaken_.begin()->second);
    taken_.insert(untaken_.begin()->first);
    untaken_.erase(untaken_.begin());
  }
  return out;
}

std::vector<GnssFix> OdometryNode::takeAllFixes() {
  return takeFixesUpTo(std::numeric_limits<double>::infinity());
}

std::optional<Eigen::Isometry3d> OdometryNode::gnssCalibration() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return T_sensor_gnss_;
}

std::optional<IncomingScan> OdometryNode::next(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto ready = [&] {
    if (waiting_.empty()) return false;
    return !options_.lossless || waiting_.begin()->first == next_expected_;
  };
  cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return ready() || endedLocked(); });
  if (!ready()) return std::nullopt;
  IncomingScan out = std::move(waiting_.begin()->second);
  waiting_.erase(waiting_.begin());
  if (options_.lossless) ++next_expected_;
  busy_ = true;
  return out;
}

void OdometryNode::done(const IncomingScan& in, const Eigen::Isometry3d& T, int status) {
  pose_t p;
  p.utime = in.utime;
  p.scan_id = in.seq;
  p.frame = options_.frame;
  p.child_frame = options_.child_frame;
  double a[7];
  ipc::poseToArray(T, a);
  for (int i = 0; i < 3; ++i) p.position[i] = a[i];
  for (int i = 0; i < 4; ++i) p.orientation[i] = a[3 + i];
  p.status = static_cast<std::int8_t>(status);
  lcm_.publish(ipc::kPoseChannel, &p);
  publishMapPoints(in, T);
  std::lock_guard<std::mutex> lock(mutex_);
  busy_ = false;
  ++stats_.scans_processed;
  last_done_utime_ = in.utime;
  stats_.acked_seq = options_.lossless ? next_expected_ - 1 : std::max(stats_.acked_seq, in.seq);
  publishAckLocked();
  cv_.notify_all();
}

void OdometryNode::publishMapPoints(const IncomingScan& in, const Eigen::Isometry3d& T) {
  const std::size_t max_points = options_.map_stream_max_points;
  const std::size_t n = in.scan.points.size();
  if (max_points == 0 || (n == 0 && !options_.map_source)) return;
  const auto period_us = static_cast<std::int64_t>(options_.map_stream_period_s * 1e6);
  if (last_map_utime_ && in.utime - *last_map_utime_ < period_us && in.utime >= *last_map_utime_) return;
  last_map_utime_ = in.utime;
  const auto t0 = Clock::now();
  // every k-th point: a few thousand transforms and a 36 kB message, after the pose went out
  const map_points_t m = options_.map_source
                             ? ipc::mapPointsMessage(options_.map_source(), in.seq, in.utime, max_points,
                                                     &in.scan, T, options_.map_stream_max_scan_points)
                             : ipc::mapPointsMessage(in.scan, T, in.seq, in.utime, max_points);
  lcm_.publish(ipc::kMapPointsChannel, &m);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.map_messages;
  stats_.map_stream_ms += ms;
}

bool OdometryNode::endedLocked() const {
  if (!stats_.end_seen || busy_) return false;
  if (options_.lossless) {
    // Every scan, and every fix the end announced (the driver resends them until we hold them).
    return next_expected_ > stats_.end_last_seq && static_cast<std::int64_t>(fixes_.size()) >= end_num_fixes_;
  }
  return waiting_.empty();
}

bool OdometryNode::ended() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return endedLocked();
}

void OdometryNode::publishAckLocked() {
  scan_ack_t a;
  a.utime = nowUtime();
  a.acked_seq = stats_.acked_seq;
  a.scans_processed = static_cast<std::int64_t>(stats_.scans_processed);
  a.end_of_stream = endedLocked() ? 1 : 0;
  a.fixes_received = static_cast<std::int64_t>(fixes_.size());
  lcm_.publish(ipc::kScanAckChannel, &a);
}

void OdometryNode::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  if (now - last_status_ < std::chrono::duration<double>(options_.status_period_s)) return;
  last_status_ = now;
  const double silent_s = std::chrono::duration<double>(now - last_scan_).count();
  if (!endedLocked() && silent_s > options_.silence_warning_s) {
    last_error_ = "waiting for the driver: no scan for " + std::to_string(static_cast<int>(silent_s)) + " s";
  }
  const status_t s = statusLocked();
  lcm_.publish(ipc::kStatusChannel, &s);
  publishAckLocked();
}

void OdometryNode::setExtraStatus(std::function<std::vector<std::pair<std::string, std::int64_t>>()> counters,
                                  std::function<std::int64_t()> revision) {
  std::lock_guard<std::mutex> lock(mutex_);
  extra_counters_ = std::move(counters);
  extra_revision_ = std::move(revision);
}

OdometryNodeStats OdometryNode::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  OdometryNodeStats s = stats_;
  s.lag_s = static_cast<double>(newest_utime_ - last_done_utime_) * 1e-6;
  return s;
}

std::string OdometryNode::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

status_t OdometryNode::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return statusLocked();
}

status_t OdometryNode::statusLocked() const {
  status_t s;
  s.utime = nowUtime();
  s.process = options_.process_name;
  s.pid = static_cast<std::int32_t>(::getpid());
  s.revision = extra_revision_ ? extra_revision_() : 0;
  s.lag_s = stats_.scans_processed > 0 ? static_cast<double>(newest_utime_ - last_done_utime_) * 1e-6 : 0.0;
  s.queue_depth = static_cast<std::int32_t>(waiting_.size());
  std::vector<std::pair<std::string, std::int64_t>> counters = {
      {"scans_received", static_cast<std::int64_t>(stats_.scans_received)},
      {"scans_processed", static_cast<std::int64_t>(stats_.scans_processed)},
      {"scans_dropped", static_cast<std::int64_t>(stats_.scans_dropped)},
      {"scans_lost", static_cast<std::int64_t>(stats_.scans_lost)},
      {"scans_duplicate", static_cast<std::int64_t>(stats_.scans_duplicate)},
      {"scans_overflow", static_cast<std::int64_t>(stats_.scans_overflow)},
      {"decode_errors", static_cast<std::int64_t>(stats_.decode_errors)},
      {"invalid_messages", static_cast<std::int64_t>(stats_.invalid_messages)},
      {"gnss_received", static_cast<std::int64_t>(stats_.gnss_received)},
      {"gnss_invalid", static_cast<std::int64_t>(stats_.gnss_invalid)},
      {"map_messages", static_cast<std::int64_t>(stats_.map_messages)},
      {"map_stream_us", static_cast<std::int64_t>(stats_.map_stream_ms * 1000.0)},
      {"stream_restarts", static_cast<std::int64_t>(stats_.stream_restarts)},
      {"since_last_scan_ms",
       static_cast<std::int64_t>(
           std::chrono::duration<double, std::milli>(Clock::now() - last_scan_).count())},
      {"acked_seq", stats_.acked_seq},
      {"end_of_stream", stats_.end_seen ? 1 : 0},
  };
  appendResourceCounters(counters);  // rss_kib, open_fds, threads: a leak shows over hours
  if (extra_counters_) {
    for (auto& c : extra_counters_()) counters.push_back(std::move(c));
  }
  for (const auto& [name, value] : counters) {
    s.counter_names.push_back(name);
    s.counter_values.push_back(value);
  }
  s.num_counters = static_cast<std::int32_t>(s.counter_names.size());
  s.last_error = last_error_;
  return s;
}

}  // namespace suma::deploy
