#include "suma/deploy/graph_node.hpp"

#include <cmath>
#include <cstring>

#include <unistd.h>

#include "suma/core/errors.hpp"
#include "suma/core/se3.hpp"
#include "suma/deploy/process_resources.hpp"
#include "wall_clock.hpp"

namespace suma::deploy {

namespace {

using Clock = std::chrono::steady_clock;

using detail::nowUtime;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

GraphNode::GraphNode(lcm::LCM& lcm, const GraphNodeOptions& options) : lcm_(lcm), options_(options) {
  if (options.journal_path.empty()) throw ConfigError("graph node: a journal file is required");
  if (!lcm.good()) throw Error("graph node: the LCM instance is not usable (bad URL or no multicast route?)");
  pipeline::OptimiserLinkOptions lo = options.optimiser;
  lo.gnss_from_first_fix = true;  // whether fixes come is the odometry's to know: the first one says
  link_ = std::make_unique<pipeline::OptimiserLink>(lo);
  std::lock_guard<std::mutex> lock(mutex_);
  journal_ = std::make_unique<EdgeJournal>(
      options.journal_path, [this](std::uint8_t type, const std::vector<std::uint8_t>& payload) {
        if (type == kRevisionRecord && payload.size() == 8) {
          std::int64_t r = 0;
          std::memcpy(&r, payload.data(), 8);
          revision_ = std::max(revision_, r);
          return;
        }
        const auto msg = type == kEdgeRecord ? ipc::decode<pose_graph_edge_t>(payload.data(), payload.size())
                                             : std::nullopt;
        if (!msg || msg->seq != next_seq_) {
          ++stats_.invalid_messages;
          errorLocked("journal " + options_.journal_path + ": a record of unknown type or out of sequence");
          return;
        }
        const ipc::WireEdge w = ipc::fromMessage(*msg, options_.journal_path);
        ++next_seq_;
        ++stats_.edges_replayed;
        applyLocked(w);
      });
  stats_.journal_torn_records = journal_->replay().torn;
  stats_.journal_torn_bytes = journal_->replay().torn_bytes;
  if (journal_->replay().torn > 0) {
    errorLocked("journal " + options_.journal_path + ": dropped a torn last record (" +
                std::to_string(journal_->replay().torn_bytes) + " bytes)");
  }
  // A restart answers with the whole graph; with GNSS factors the replay's last update answers (held_),
  // and an optimisation here would change what the next update takes (the schedule of decision 86).
  if (next_seq_ > 0 && !link_->gnssActive()) link_->requestOptimisation();
  sub_ = lcm_.subscribe(ipc::kEdgeChannel, &GraphNode::onEdge, this);
  publishAckLocked(true);
  last_status_ = Clock::now();
}

GraphNode::~GraphNode() {
  if (sub_ != nullptr) lcm_.unsubscribe(sub_);
}

void GraphNode::errorLocked(const std::string& what) { last_error_ = what; }

void GraphNode::setPoseLocked(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T) {
  link_->addPose(id, timestamp_s, T);
  const auto it = index_.find(id);
  if (it != index_.end()) {
    estimates_[it->second] = T;
    return;
  }
  index_.emplace(id, order_.size());
  order_.push_back(id);
  estimates_.push_back(T);
}

void GraphNode::holdCorrectionsLocked(bool force) {
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> c = link_->takeCorrections();
  if (c.empty() && force && held_.empty()) {
    for (std::size_t k = 0; k < order_.size(); ++k) c.emplace_back(order_[k], estimates_[k]);
  }
  if (c.empty()) return;
  for (const auto& [id, T] : c) estimates_[index_.at(id)] = T;
  held_ = std::move(c);  // every pose: replaces what was not published yet
}

void GraphNode::applyLocked(const ipc::WireEdge& w) {
  const PoseGraphEdge& e = w.edge;
  try {
    // The fixes first: the in-process pipeline hands them to its graph between scans, before the
    // next scan's edge.
    if (w.T_sensor_gnss && !calibrated_) {
      link_->setGnssCalibration(*w.T_sensor_gnss);
      calibrated_ = true;
    }
    for (const GnssFix& f : w.fixes) link_->addFix(f);
    if (w.fixes_only) {
      ++stats_.fixes_entries;
      if (link_->gnssActive()) {
        link_->updateGnss();  // the last fixes in, as suma run's end does
      } else {
        link_->requestOptimisation();  // no fixes at all: still an answer over everything
      }
      link_->waitIdle();
      holdCorrectionsLocked(true);
      return;
    }
    if (order_.empty() && index_.count(e.from) == 0)
      setPoseLocked(e.from, w.from_time_s, orthonormalised(w.T_world_from));
    const auto from = index_.find(e.from);
    if (from == index_.end()) {
      throw Error("edge " + std::to_string(w.seq) + " starts at unknown pose " + std::to_string(e.from));
    }
    if (index_.count(e.to) == 0) {
      if (e.kind != PoseGraphEdge::Kind::Odometry) {
        throw Error("loop edge " + std::to_string(w.seq) + " reaches unknown pose " + std::to_string(e.to));
      }
      setPoseLocked(e.to, w.to_time_s, orthonormalised(estimates_[from->second] * e.T_from_to));
    }
    link_->addEdge(e);
    // With GNSS factors the link hands out corrections only at its updates: taken at once, so the
    // next pose is chained in the same frame in every run and in a replay.
    if (link_->gnssActive()) holdCorrectionsLocked(false);
  } catch (const Error& err) {
    ++stats_.edges_rejected;
    errorLocked(std::string("graph refused an edge: ") + err.what());
  }
}

void GraphNode::onEdge(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto msg = ipc::decode<pose_graph_edge_t>(rbuf->data, rbuf->data_size);
  if (!msg) {
    ++stats_.decode_errors;
    errorLocked("a message on " + channel + " is no pose_graph_edge_t (wrong type or truncated)");
    return;
  }
  ipc::WireEdge w;
  try {
    w = ipc::fromMessage(*msg, channel);
  } catch (const InputError& err) {
    ++stats_.invalid_messages;
    errorLocked(err.what());
    return;
  }
  ++stats_.edges_received;
  if (w.seq < next_seq_) {
    ++stats_.edges_duplicate;
    publishAckLocked(false);  // its ack was lost: say it again
    return;
  }
  const auto* bytes = static_cast<const std::uint8_t*>(rbuf->data);
  if (w.seq > next_seq_) {
    if (pending_.count(w.seq) == 0) {
      if (pending_.size() >= options_.max_out_of_order) {
        ++stats_.edges_overflow;
      } else {
        pending_.emplace(w.seq, std::vector<std::uint8_t>(bytes, bytes + rbuf->data_size));
        ++stats_.edges_out_of_order;
      }
    }
    // Once per gap at once, then at most every resend_request_period_s while it stays open.
    if (last_resend_acked_ != next_seq_ - 1 ||
        seconds(Clock::now() - last_resend_request_) >= options_.resend_request_period_s) {
      publishAckLocked(true);
    }
    return;
  }
  // w.seq == next_seq_: journal it and everything that waited for it, durably, then acknowledge.
  std::vector<ipc::WireEdge> batch{w};
  const std::uint64_t journal_size = journal_->sizeBytes();
  try {
    journal_->append(kEdgeRecord, bytes, rbuf->data_size);
    while (!pending_.empty() &&
           pending_.begin()->first == next_seq_ + static_cast<std::int64_t>(batch.size())) {
      const std::vector<std::uint8_t>& b = pending_.begin()->second;
      batch.push_back(ipc::fromMessage(*ipc::decode<pose_graph_edge_t>(b.data(), b.size()), channel));
      journal_->append(kEdgeRecord, b.data(), b.size());
      pending_.erase(pending_.begin());
    }
    journal_->sync();
  } catch (const Error& err) {
    // Not durable: not acknowledged, not applied, cut from the file; the sender resends (the edges
    // taken from the buffer included: they are not acknowledged either).
    errorLocked(err.what());
    try {
      journal_->truncateTo(journal_size);
    } catch (const Error& again) {
      errorLocked(std::string(err.what()) + "; " + again.what());
    }
    return;
  }
  for (const ipc::WireEdge& b : batch) applyLocked(b);
  next_seq_ += static_cast<std::int64_t>(batch.size());
  stats_.edges_journaled += batch.size();
  lag_s_ = static_cast<double>(nowUtime() - batch.back().utime) * 1e-6;
  publishAckLocked(false);
  if (!held_.empty()) publishCorrectionsLocked();  // edge_seq: this batch's last (a FIXES entry's answer)
}

void GraphNode::publishAckLocked(bool resend) {
  edge_ack_t ack;
  ack.utime = nowUtime();
  ack.acked_seq = next_seq_ - 1;
  ack.graph_revision = revision_;
  ack.resend = resend ? 1 : 0;
  if (resend) {
    ++stats_.resend_requests;
    last_resend_request_ = Clock::now();
    last_resend_acked_ = ack.acked_seq;
  }
  lcm_.publish(ipc::kAckChannel, &ack);
}

bool GraphNode::publishCorrectionsLocked() {
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> poses;
  try {
    poses = link_->takeCorrections();
  } catch (const Error& err) {
    errorLocked(std::string("optimisation failed: ") + err.what());
    return false;
  }
  if (poses.empty()) poses.swap(held_);
  held_.clear();
  if (poses.empty()) return false;
  for (const auto& [id, T] : poses) estimates_[index_.at(id)] = T;
  const std::int64_t revision = revision_ + 1;
  std::uint8_t payload[8];
  std::memcpy(payload, &revision, 8);
  const std::uint64_t journal_size = journal_->sizeBytes();
  try {
    journal_->append(kRevisionRecord, payload, 8);
    journal_->sync();
  } catch (const Error& err) {
    errorLocked(err.what());  // published anyway: a revision is only lost after a restart
    try {
      journal_->truncateTo(journal_size);
    } catch (const Error&) {
    }
  }
  revision_ = revision;
  ipc::Corrections c;
  c.revision = revision;
  c.edge_seq = next_seq_ - 1;
  c.utime = nowUtime();
  c.poses = std::move(poses);
  const corrected_poses_t msg = ipc::toMessage(c);
  lcm_.publish(ipc::kCorrectionsChannel, &msg);
  ++stats_.corrections_published;
  return true;
}

bool GraphNode::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool published = publishCorrectionsLocked();
  if (seconds(Clock::now() - last_status_) >= options_.status_period_s) {
    last_status_ = Clock::now();
    const status_t s = statusLocked();
    lcm_.publish(ipc::kStatusChannel, &s);
    publishAckLocked(!pending_.empty());
  }
  return published;
}

void GraphNode::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  link_->requestOptimisation();
  // Without GNSS factors the wait is the optimiser's alone: no lock, the handlers go on meanwhile.
  // With them waitIdle() takes the result into the link's state, which the handlers change too.
  if (!link_->gnssActive()) lock.unlock();
  std::string failed;
  try {
    link_->waitIdle();
  } catch (const Error& err) {
    failed = std::string("optimisation failed: ") + err.what();
  }
  if (!lock.owns_lock()) lock.lock();
  if (!failed.empty()) errorLocked(failed);
  publishCorrectionsLocked();
}

std::int64_t GraphNode::ackedSeq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_seq_ - 1;
}

std::int64_t GraphNode::revision() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return revision_;
}

GraphNodeStats GraphNode::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string GraphNode::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

std::vector<ipc::WireEdge> GraphNode::edges() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ipc::WireEdge> out;
  journal_->forEachRecord([&](std::uint8_t type, const std::vector<std::uint8_t>& payload) {
    if (type != kEdgeRecord) return;
    if (const auto msg = ipc::decode<pose_graph_edge_t>(payload.data(), payload.size()))
      out.push_back(ipc::fromMessage(*msg, options_.journal_path));
  });
  return out;
}

std::size_t GraphNode::numPoses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return order_.size();
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> GraphNode::poses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
  for (std::size_t k = 0; k < order_.size(); ++k) out.emplace_back(order_[k], estimates_[k]);
  return out;
}

pipeline::OnlineGnssStats GraphNode::gnssStats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_->gnssStats();
}

std::optional<geo::Georeference> GraphNode::gnssGeoreference() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return link_->gnssGeoreference();
}

status_t GraphNode::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return statusLocked();
}

status_t GraphNode::statusLocked() const {
  status_t s;
  s.utime = nowUtime();
  s.process = options_.process_name;
  s.pid = static_cast<std::int32_t>(::getpid());
  s.revision = revision_;
  s.lag_s = lag_s_;
  s.queue_depth = static_cast<std::int32_t>(pending_.size());
  const std::pair<const char*, std::uint64_t> counters[] = {
      {"edges_held", static_cast<std::uint64_t>(next_seq_)},  // = acked_seq + 1
      {"poses", order_.size()},
      {"edges_received", stats_.edges_received},
      {"edges_journaled", stats_.edges_journaled},
      {"edges_replayed", stats_.edges_replayed},
      {"edges_duplicate", stats_.edges_duplicate},
      {"edges_out_of_order", stats_.edges_out_of_order},
      {"edges_overflow", stats_.edges_overflow},
      {"edges_rejected", stats_.edges_rejected},
      {"decode_errors", stats_.decode_errors},
      {"invalid_messages", stats_.invalid_messages},
      {"resend_requests", stats_.resend_requests},
      {"corrections_published", stats_.corrections_published},
      {"journal_torn_records", stats_.journal_torn_records},
  };
  for (const auto& [name, value] : counters) {
    s.counter_names.emplace_back(name);
    s.counter_values.push_back(static_cast<std::int64_t>(value));
  }
  // The online GNSS factors (decision 104): what suma run's summary line says, as counters.
  const pipeline::OnlineGnssStats g = link_->gnssStats();
  const std::pair<const char*, std::int64_t> gnss[] = {
      {"gnss_active", link_->gnssActive() ? 1 : 0},
      {"gnss_fixes", static_cast<std::int64_t>(g.fixes)},
      {"gnss_updates", static_cast<std::int64_t>(g.updates)},
      {"gnss_priors", static_cast<std::int64_t>(g.priors)},
      {"gnss_gated_out", static_cast<std::int64_t>(g.gated_out)},
      {"gnss_downweighted", static_cast<std::int64_t>(g.downweighted)},
      {"gnss_first_scan", g.first_scan ? static_cast<std::int64_t>(*g.first_scan) : -1},
      {"gnss_drift_scan", g.drift_scan ? static_cast<std::int64_t>(*g.drift_scan) : -1},
      {"gnss_odometry_sigma_um", static_cast<std::int64_t>(std::llround(g.odometry_sigma_m * 1e6))},
      {"gnss_fixes_entries", static_cast<std::int64_t>(stats_.fixes_entries)},
  };
  for (const auto& [name, value] : gnss) {
    s.counter_names.emplace_back(name);
    s.counter_values.push_back(value);
  }
  std::vector<std::pair<std::string, std::int64_t>> resources;
  appendResourceCounters(resources);  // rss_kib, open_fds, threads: a leak shows over hours
  for (auto& [name, value] : resources) {
    s.counter_names.push_back(std::move(name));
    s.counter_values.push_back(value);
  }
  s.num_counters = static_cast<std::int32_t>(s.counter_names.size());
  s.last_error = last_error_;
  return s;
}

}  // namespace suma::deploy
