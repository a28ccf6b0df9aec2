#include "suma/deploy/lcm_graph_link.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/errors.hpp"
#include "suma/graph/background_optimiser.hpp"
#include "wall_clock.hpp"

namespace suma::deploy {

namespace {

using Clock = std::chrono::steady_clock;

using detail::nowUtime;

}  // namespace

LcmGraphLink::LcmGraphLink(lcm::LCM& lcm, const LcmGraphLinkOptions& options) : lcm_(lcm), options_(options) {
  if (!lcm.good())
    throw Error("LCM graph link: the LCM instance is not usable (bad URL or no multicast route?)");
  subs_.push_back(lcm_.subscribe(ipc::kAckChannel, &LcmGraphLink::onAck, this));
  subs_.push_back(lcm_.subscribe(ipc::kCorrectionsChannel, &LcmGraphLink::onCorrections, this));
}

LcmGraphLink::~LcmGraphLink() {
  for (lcm::Subscription* s : subs_) lcm_.unsubscribe(s);
}

void LcmGraphLink::addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(id);
  if (it != index_.end()) {
    estimates_[it->second] = T;
    times_[it->second] = timestamp_s;
  } else {
    index_.emplace(id, order_.size());
    order_.push_back(id);
    estimates_.push_back(T);
    times_.push_back(timestamp_s);
  }
  if (!options_.publish_poses) return;
  pose_t p;
  p.utime = static_cast<std::int64_t>(std::llround(timestamp_s * 1e6));
  p.scan_id = id;
  p.frame = options_.frame;
  p.child_frame = options_.child_frame;
  double a[7];
  ipc::poseToArray(T, a);
  for (int i = 0; i < 3; ++i) p.position[i] = a[i];
  for (int i = 0; i < 4; ++i) p.orientation[i] = a[3 + i];
  p.status = 0;
  lcm_.publish(ipc::kPoseChannel, &p);
}

void LcmGraphLink::addEdge(const PoseGraphEdge& edge) {
  std::lock_guard<std::mutex> lock(mutex_);
  ipc::WireEdge w;
  w.seq = next_seq_++;
  w.utime = nowUtime();
  w.edge = edge;
  if (edge.kind == PoseGraphEdge::Kind::Loop) {
    last_loop_seq_ = w.seq;
    ++stats_.loop_edges_sent;
  }
  const auto from = index_.find(edge.from);
  if (from != index_.end()) {
    w.T_world_from = estimates_[from->second];
    w.from_time_s = times_[from->second];
  }
  if (const auto to = index_.find(edge.to); to != index_.end()) w.to_time_s = times_[to->second];
  sendLocked(w);
}

void LcmGraphLink::addFixes(const std::vector<GnssFix>& fixes, const std::optional<Eigen::Isometry3d>& T) {
  std::lock_guard<std::mutex> lock(mutex_);
  queued_fixes_.insert(queued_fixes_.end(), fixes.begin(), fixes.end());
  if (T) T_sensor_gnss_ = T;
}

std::int64_t LcmGraphLink::sendFixes() {
  std::lock_guard<std::mutex> lock(mutex_);
  ipc::WireEdge w;
  w.seq = next_seq_++;
  w.utime = nowUtime();
  w.fixes_only = true;
  sendLocked(w);
  return w.seq;
}

void LcmGraphLink::sendLocked(ipc::WireEdge& w) {
  w.fixes = std::move(queued_fixes_);
  queued_fixes_.clear();
  w.T_sensor_gnss = T_sensor_gnss_;
  stats_.fixes_sent += w.fixes.size();
  const pose_graph_edge_t msg = ipc::toMessage(w);
  Pending p;
  p.bytes.resize(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(p.bytes.data(), 0, static_cast<int>(p.bytes.size()));
  p.sent = Clock::now();
  ++stats_.edges_sent;
  if (options_.drop_first_send && options_.drop_first_send(w.seq)) {
    ++stats_.edges_dropped_by_hook;
  } else {
    lcm_.publish(ipc::kEdgeChannel, p.bytes.data(), static_cast<unsigned int>(p.bytes.size()));
  }
  unacked_.emplace(w.seq, std::move(p));
}

std::size_t LcmGraphLink::resendLocked(bool all) {
  const auto now = Clock::now();
  const auto timeout = std::chrono::duration<double>(options_.resend_timeout_s);
  if (!all && (unacked_.empty() || now - unacked_.begin()->second.sent < timeout)) return 0;
  std::size_t n = 0;
  for (auto& [seq, p] : unacked_) {
    lcm_.publish(ipc::kEdgeChannel, p.bytes.data(), static_cast<unsigned int>(p.bytes.size()));
    p.sent = now;
    ++n;
  }
  stats_.edges_resent += n;
  return n;
}

std::size_t LcmGraphLink::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  return resendLocked(false);
}

void LcmGraphLink::onAck(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto ack = ipc::decode<edge_ack_t>(rbuf->data, rbuf->data_size);
  if (!ack) {
    ++stats_.decode_errors;
    last_error_ = "a message on " + channel + " is no edge_ack_t (wrong type or truncated)";
    return;
  }
  if (ack->acked_seq >= next_seq_) {
    // The optimiser holds edges this run never sent: another odometry run wrote its journal.
    ++stats_.invalid_messages;
    last_error_ = "the optimiser acknowledges edge " + std::to_string(ack->acked_seq) + " but only " +
                  std::to_string(next_seq_) + " were sent: is its journal from another run?";
    return;
  }
  unacked_.erase(unacked_.begin(), unacked_.upper_bound(ack->acked_seq));
  stats_.acked_seq = std::max(stats_.acked_seq, ack->acked_seq);
  if (ack->resend != 0) {
    ++stats_.resend_requests;
    resendLocked(true);
  }
}

void LcmGraphLink::onCorrections(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto msg = ipc::decode<corrected_poses_t>(rbuf->data, rbuf->data_size);
  if (!msg) {
    ++stats_.decode_errors;
    last_error_ = "a message on " + channel + " is no corrected_poses_t (wrong type or truncated)";
    return;
  }
  ipc::Corrections c;
  try {
    c = ipc::fromMessage(*msg, channel);
  } catch (const InputError& e) {
    ++stats_.invalid_messages;
    last_error_ = e.what();
    return;
  }
  ++stats_.corrections_received;
  if (c.revision <= received_revision_) {
    ++stats_.corrections_stale;
    return;
  }
  if (latest_) ++stats_.corrections_superseded;
  received_revision_ = c.revision;
  corrections_edge_seq_ = std::max(corrections_edge_seq_, c.edge_seq);
  latest_ = std::move(c);
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> LcmGraphLink::takeCorrections() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
  if (!latest_) return out;
  const ipc::Corrections c = std::move(*latest_);
  latest_.reset();
  // The corrected poses replace the estimates; the poses after the last one the optimiser knew are
  // carried along rigidly with it (graph::carryAlong, the in-process optimiser's rule).
  std::size_t last = 0;
  bool any = false;
  std::vector<Eigen::Isometry3d> corrected = estimates_;
  for (const auto& [id, T] : c.poses) {
    const auto it = index_.find(id);
    if (it == index_.end()) continue;  // not a scan of this run
    corrected[it->second] = T;
    if (!any || it->second > last) last = it->second;
    any = true;
  }
  if (!any) return out;
  graph::carryAlong(corrected, estimates_, last);
  estimates_ = std::move(corrected);
  stats_.revision = c.revision;
  ++stats_.corrections_applied;
  out.reserve(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) out.emplace_back(order_[k], estimates_[k]);
  return out;
}

std::size_t LcmGraphLink::unacknowledged() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return unacked_.size();
}

std::int64_t LcmGraphLink::lastLoopSeq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_loop_seq_;
}

std::int64_t LcmGraphLink::correctionsEdgeSeq() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return corrections_edge_seq_;
}

LcmGraphLinkStats LcmGraphLink::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string LcmGraphLink::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

}  // namespace suma::deploy
