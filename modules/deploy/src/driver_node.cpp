#include "suma/deploy/driver_node.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <thread>

#include <unistd.h>

#include "suma/core/errors.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/io/prefetcher.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "wall_clock.hpp"

namespace suma::deploy {

namespace {

using Clock = std::chrono::steady_clock;
using detail::nowUtime;

}  // namespace

namespace {
constexpr double kLatencyLowMs = 0.01;      // the first bin's lower edge
constexpr double kLatencyStep = 1.01;       // each bin 1 % wider than the one before
constexpr std::size_t kLatencyBins = 1621;  // up to 0.01 ms x 1.01^1620 = 100 s and beyond
}  // namespace

LatencyRecord::LatencyRecord() : bins_(kLatencyBins, 0) { recent_.reserve(kRecent); }

void LatencyRecord::add(double ms) {
  if (!(ms >= 0.0)) ms = 0.0;  // NaN or a clock step back
  const double k = ms > kLatencyLowMs ? std::log(ms / kLatencyLowMs) / std::log(kLatencyStep) : 0.0;
  ++bins_[std::min(kLatencyBins - 1, static_cast<std::size_t>(k))];
  if (recent_.size() < kRecent) {
    recent_.push_back(ms);
  } else {
    recent_[next_] = ms;
  }
  next_ = (next_ + 1) % kRecent;
  min_ = count_ == 0 ? ms : std::min(min_, ms);
  max_ = count_ == 0 ? ms : std::max(max_, ms);
  ++count_;
}

double LatencyRecord::quantile(double p) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::uint64_t>(std::clamp(p, 0.0, 1.0) * static_cast<double>(count_ - 1));
  std::uint64_t seen = 0;
  for (std::size_t k = 0; k < bins_.size(); ++k) {
    seen += bins_[k];
    if (seen > rank) {
      const double centre = kLatencyLowMs * std::pow(kLatencyStep, static_cast<double>(k) + 0.5);
      return std::clamp(centre, min_, max_);
    }
  }
  return max_;
}

std::vector<double> LatencyRecord::recent() const {
  if (recent_.size() < kRecent) return recent_;
  std::vector<double> out(recent_.begin() + static_cast<std::ptrdiff_t>(next_), recent_.end());
  out.insert(out.end(), recent_.begin(), recent_.begin() + static_cast<std::ptrdiff_t>(next_));
  return out;
}

DriverNode::DriverNode(lcm::LCM& lcm, const DriverNodeOptions& options) : lcm_(lcm), options_(options) {
  if (!lcm.good()) throw Error("driver: the LCM instance is not usable (bad URL or no multicast route?)");
  if (options_.lossless && options_.window == 0)
    throw ConfigError("driver: the lossless window must be >= 1");
  if (!(options_.rate >= 0.0) || !std::isfinite(options_.rate))
    throw ConfigError("driver: rate must be >= 0");
  sub_ = lcm_.subscribe(ipc::kScanAckChannel, &DriverNode::onAck, this);
  pose_sub_ = lcm_.subscribe(ipc::kPoseChannel, &DriverNode::onPose, this);
}

DriverNode::~DriverNode() {
  lcm_.unsubscribe(sub_);
  lcm_.unsubscribe(pose_sub_);
}

void DriverNode::onPose(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  const auto now = Clock::now();
  const auto m = ipc::decode<pose_t>(rbuf->data, rbuf->data_size);
  if (!m) return;  // not ours to judge: the pose's consumers count bad poses
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = published_at_.find(m->scan_id);
  if (it == published_at_.end()) return;
  stats_.latency.add(std::chrono::duration<double, std::milli>(now - it->second).count());
  published_at_.erase(published_at_.begin(), std::next(it));
}

void DriverNode::onAck(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto m = ipc::decode<scan_ack_t>(rbuf->data, rbuf->data_size);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!m) {
    if (stats_.decode_errors++ == 0) last_error_ = "undecodable message on " + channel;
    return;
  }
  ++stats_.acks_received;
  if (m->acked_seq > stats_.acked_seq) {
    stats_.acked_seq = m->acked_seq;
    last_progress_ = Clock::now();
  }
  // Not only when the acknowledgement moves: an odometry that held these seqs before this driver
  // sent them (a restarted driver without resume) acknowledges them with the same acked_seq, and
  // they would wait in flight for ever (resent every resend_timeout_s).
  const std::size_t before = in_flight_.size();
  while (!in_flight_.empty() && in_flight_.front().seq <= m->acked_seq) in_flight_.pop_front();
  if (in_flight_.size() != before) last_progress_ = Clock::now();
  odometry_fixes_ = std::max(odometry_fixes_, m->fixes_received);
  if (m->end_of_stream == 1) stats_.end_acknowledged = true;
  cv_.notify_all();
}

bool DriverNode::waitForWindow(std::size_t limit) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (in_flight_.size() >= limit && limit > 0) ++stats_.waits;
  while (in_flight_.size() >= std::max<std::size_t>(limit, 1) || (limit == 0 && !in_flight_.empty())) {
    if (stop_) return false;
    cv_.wait_for(lock, std::chrono::milliseconds(50));
    if (!in_flight_.empty() &&
        Clock::now() - last_progress_ > std::chrono::duration<double>(options_.resend_timeout_s)) {
      for (const InFlight& f : in_flight_) {  // the same bytes again; the odometry drops duplicates
        lcm_.publish(ipc::kScanChannel, f.bytes.data(), static_cast<unsigned int>(f.bytes.size()));
        ++stats_.scans_resent;
      }
      last_progress_ = Clock::now();
    }
    lock.unlock();
    publishStatusIfDue();
    lock.lock();
  }
  return true;
}

void DriverNode::run(const io::ScanSource& source) {
  sensor_ = options_.sensor.empty() ? source.sensorLabel() : options_.sensor;
  const std::size_t n = options_.max_scans == 0 ? source.size() : std::min(options_.max_scans, source.size());
  std::vector<GnssFix> fixes;
  if (options_.publish_gnss) fixes = source.gnss();
  const std::optional<Eigen::Isometry3d> T_sensor_gnss = source.T_sensor_gnss();
  std::sort(fixes.begin(), fixes.end(),
            [](const GnssFix& a, const GnssFix& b) { return a.timestamp_s < b.timestamp_s; });
  std::size_t next_fix = 0;
  std::vector<gnss_t> sent;  // lossless: the fixes published, for the end's resends
  const auto publishNextFix = [&] {
    const gnss_t g = publishFix(fixes[next_fix], T_sensor_gnss);
    if (options_.lossless) sent.push_back(g);
  };
  const std::size_t first = options_.lossless ? resumeAfter(n) : 0;
  io::Prefetcher prefetch(source, 4, first, n);
  const auto start = Clock::now();
  const double t0 = n > 0 ? source.timestamp(0) : 0.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_progress_ = start;
  }
  std::int64_t last_seq = static_cast<std::int64_t>(first) - 1;
  for (std::size_t i = first; i < n && !stop_; ++i) {
    std::optional<io::Prefetcher::Item> item;
    try {
      item = prefetch.next();
    } catch (const InputError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.scans_unreadable;
      last_error_ = std::string("skipped: ") + e.what();
      continue;
    }
    if (!item) break;
    const Scan& scan = item->scan;
    if (options_.lossless) {
      if (!waitForWindow(options_.window)) break;
    } else if (options_.rate > 0.0) {
      const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>((scan.timestamp_s - t0) / options_.rate));
      while (!stop_ && Clock::now() < due) {
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
        publishStatusIfDue();
      }
      const double late = std::chrono::duration<double>(Clock::now() - due).count();
      std::lock_guard<std::mutex> lock(mutex_);
      lag_s_ = late;
      if (late > 0.1) ++stats_.late_scans;
    }
    if (stop_) break;
    for (; next_fix < fixes.size() && fixes[next_fix].timestamp_s <= scan.timestamp_s; ++next_fix)
      publishNextFix();
    last_seq = publishScan(scan);
    publishStatusIfDue();
  }
  // The fixes after the last scan's time (a fix is small: no pacing for them).
  for (; !stop_ && next_fix < fixes.size() && (options_.max_scans == 0 || n == source.size()); ++next_fix)
    publishNextFix();
  // Lossless: everything acknowledged before the end is announced (the resends go on meanwhile).
  if (options_.lossless) waitForWindow(0);
  announceEnd(last_seq, sent);
  publishStatusIfDue(true);
}

std::size_t DriverNode::resumeAfter(std::size_t n) {
  if (!(options_.resume_wait_s > 0.0) || n == 0) return 0;
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::duration<double>(options_.resume_wait_s),
               [&] { return stats_.acks_received > 0 || stop_; });
  if (stats_.acked_seq < 0) return 0;  // a fresh odometry (or none yet): from the first scan
  const std::size_t first = std::min(n, static_cast<std::size_t>(stats_.acked_seq) + 1);
  next_seq_ = static_cast<std::int64_t>(first);
  stats_.scans_resumed = first;
  return first;
}

std::int64_t DriverNode::publishScan(const Scan& scan) {
  const std::int64_t seq = next_seq_++;
  const scan_t msg = ipc::toMessage(scan, seq, sensor_, options_.frame);
  InFlight f;
  f.seq = seq;
  f.bytes.resize(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(f.bytes.data(), 0, static_cast<int>(f.bytes.size()));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    published_at_[seq] = Clock::now();
    while (published_at_.size() > 1000) published_at_.erase(published_at_.begin());
  }
  lcm_.publish(ipc::kScanChannel, f.bytes.data(), static_cast<unsigned int>(f.bytes.size()));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.scans_published;
    stats_.bytes_published += f.bytes.size();
    if (options_.lossless) {
      if (in_flight_.empty()) last_progress_ = Clock::now();
      in_flight_.push_back(std::move(f));
    }
  }
  return seq;
}

gnss_t DriverNode::publishFix(const GnssFix& fix, const std::optional<Eigen::Isometry3d>& T_sensor_gnss) {
  const gnss_t g = ipc::toMessage(fix, "gps", T_sensor_gnss);
  lcm_.publish(ipc::kGnssChannel, &g);
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.gnss_published;
  return g;
}

void DriverNode::runLive(const std::vector<io::LiveSource*>& sources, const std::string& sensor,
                         const std::function<std::vector<std::pair<std::string, std::int64_t>>()>& counters) {
  sensor_ = options_.sensor.empty() ? sensor : options_.sensor;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_progress_ = Clock::now();
  }
  std::vector<bool> ended(sources.size(), false);
  std::size_t running = sources.size();
  std::int64_t last_seq = -1;
  std::vector<io::LiveEvent> events;
  std::vector<gnss_t> sent;  // lossless: the fixes published, for the end's resends
  while (running > 0 && !stop_) {
    for (std::size_t k = 0; k < sources.size() && !stop_; ++k) {
      if (ended[k]) continue;
      events.clear();
      if (!sources[k]->poll(events)) {
        ended[k] = true;
        --running;
      }
      for (const io::LiveEvent& e : events) {
        if (stop_) break;
        if (e.kind == io::LiveEvent::Kind::kScan) {
          if (options_.lossless && sources[k]->canWait() && !waitForWindow(options_.window)) break;
          last_seq = publishScan(e.scan);
        } else if (e.kind == io::LiveEvent::Kind::kFix) {
          if (options_.publish_gnss) {
            const gnss_t g = publishFix(e.fix);
            if (options_.lossless) sent.push_back(g);
          }
        } else {
          std::lock_guard<std::mutex> lock(mutex_);
          ++stats_.gnss_rejected;
          ++stats_.gnss_rejected_by[e.reason];
          last_error_ = "GNSS fix rejected: " + e.reason;
        }
      }
      if (counters) {
        auto c = counters();
        std::lock_guard<std::mutex> lock(mutex_);
        extra_counters_ = std::move(c);
      }
      publishStatusIfDue();
    }
  }
  if (options_.lossless) waitForWindow(0);
  announceEnd(last_seq, sent);
  publishStatusIfDue(true);
}

void DriverNode::announceEnd(std::int64_t last_seq, const std::vector<gnss_t>& fixes) {
  scan_end_t e;
  e.sensor = sensor_;
  e.last_seq = last_seq;
  e.num_scans = last_seq + 1;
  std::set<std::int64_t> utimes;
  for (const gnss_t& g : fixes) utimes.insert(g.utime);
  e.num_fixes = options_.lossless ? static_cast<std::int64_t>(utimes.size()) : 0;
  // Stopped (SIGINT): the end still goes out, for a second at most.
  const double timeout_s = stop_ ? std::min(1.0, options_.end_timeout_s) : options_.end_timeout_s;
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  std::unique_lock<std::mutex> lock(mutex_);
  int rounds = 0;
  while (!stats_.end_acknowledged && Clock::now() < end) {
    e.utime = nowUtime();
    // Lossless: a fix lost on the way is sent again (all of them: the odometry keeps one per utime).
    const bool resend_fixes = options_.lossless && odometry_fixes_ < e.num_fixes && rounds++ > 0;
    lock.unlock();
    if (resend_fixes) {
      for (const gnss_t& g : fixes) lcm_.publish(ipc::kGnssChannel, &g);
      std::lock_guard<std::mutex> relock(mutex_);
      ++stats_.gnss_resends;
    }
    lcm_.publish(ipc::kScanEndChannel, &e);
    publishStatusIfDue();
    lock.lock();
    cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stats_.end_acknowledged; });
  }
  if (!stats_.end_acknowledged) {
    last_error_ = "the end of the stream was not acknowledged (is an odometry running?)";
  }
}

void DriverNode::publishStatusIfDue(bool force) {
  status_t s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = Clock::now();
    if (!force && now - last_status_ < std::chrono::duration<double>(options_.status_period_s)) return;
    last_status_ = now;
  }
  s = status();
  lcm_.publish(ipc::kStatusChannel, &s);
}

DriverNodeStats DriverNode::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string DriverNode::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

status_t DriverNode::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  status_t s;
  s.utime = nowUtime();
  s.process = options_.process_name;
  s.pid = static_cast<std::int32_t>(::getpid());
  s.revision = 0;
  s.lag_s = lag_s_;
  s.queue_depth = static_cast<std::int32_t>(in_flight_.size());
  std::vector<double> lat = stats_.latency.recent();  // the last 100 poses
  std::sort(lat.begin(), lat.end());
  const auto q = [&](double p) {
    return lat.empty()
               ? -1
               : static_cast<std::int64_t>(1000.0 * lat[static_cast<std::size_t>(p * (lat.size() - 1))]);
  };
  const std::pair<const char*, std::int64_t> counters[] = {
      {"latency_p50_us", q(0.5)},
      {"latency_p95_us", q(0.95)},
      {"scans_published", static_cast<std::int64_t>(stats_.scans_published)},
      {"scans_resent", static_cast<std::int64_t>(stats_.scans_resent)},
      {"scans_unreadable", static_cast<std::int64_t>(stats_.scans_unreadable)},
      {"gnss_published", static_cast<std::int64_t>(stats_.gnss_published)},
      {"gnss_resends", static_cast<std::int64_t>(stats_.gnss_resends)},
      {"acks_received", static_cast<std::int64_t>(stats_.acks_received)},
      {"acked_seq", stats_.acked_seq},
      {"decode_errors", static_cast<std::int64_t>(stats_.decode_errors)},
      {"late_scans", static_cast<std::int64_t>(stats_.late_scans)},
      {"window_waits", static_cast<std::int64_t>(stats_.waits)},
      {"scans_resumed", static_cast<std::int64_t>(stats_.scans_resumed)},
      {"end_acknowledged", stats_.end_acknowledged ? 1 : 0},
      {"gnss_rejected", static_cast<std::int64_t>(stats_.gnss_rejected)},
  };
  for (const auto& [name, value] : counters) {
    s.counter_names.emplace_back(name);
    s.counter_values.push_back(value);
  }
  std::vector<std::pair<std::string, std::int64_t>> resources;
  appendResourceCounters(resources);  // rss_kib, open_fds, threads: a leak shows over hours
  for (auto& [name, value] : resources) {
    s.counter_names.push_back(std::move(name));
    s.counter_values.push_back(value);
  }
  for (const auto& [name, value] : extra_counters_) {
    s.counter_names.push_back(name);
    s.counter_values.push_back(value);
  }
  s.num_counters = static_cast<std::int32_t>(s.counter_names.size());
  s.last_error = last_error_;
  return s;
}

}  // namespace suma::deploy
