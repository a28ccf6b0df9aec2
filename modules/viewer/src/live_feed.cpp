#include "suma/viewer/live_feed.hpp"

#include <algorithm>
#include <deque>
#include <set>
#include <sstream>
#include <unordered_map>

#include <lcm/lcm-cpp.hpp>

#include "suma/core/errors.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace suma::viewer {

struct LiveFeed::Impl {
  Impl(const std::string& url, std::size_t max_points) : lcm(url), max_map_points(max_points) {}
  lcm::LCM lcm;
  std::size_t max_map_points;
  mutable std::mutex mutex;
  LiveState state;
  std::deque<std::int64_t> utimes;
  std::set<std::int64_t> edge_seqs;  // loop edges seen (the odometry resends unacknowledged ones)

  void onPose(const lcm::ReceiveBuffer* buf, const std::string& channel) {
    const auto msg = ipc::decode<pose_t>(buf->data, buf->data_size);
    std::lock_guard<std::mutex> lock(mutex);
    if (!msg) {
      ++state.bad_messages;
      return;
    }
    (void)channel;
    ++state.poses;
    state.positions[msg->scan_id] = Eigen::Vector3d(msg->position[0], msg->position[1], msg->position[2]);
    state.status[msg->scan_id] = static_cast<unsigned char>(msg->status);  // 0..3; anything else: tracking
    utimes.push_back(msg->utime);
    if (utimes.size() > 20) utimes.pop_front();
    if (utimes.size() > 1 && utimes.back() > utimes.front())
      state.hz =
          1e6 * static_cast<double>(utimes.size() - 1) / static_cast<double>(utimes.back() - utimes.front());
  }

  void onStatus(const lcm::ReceiveBuffer* buf, const std::string&) {
    const auto msg = ipc::decode<status_t>(buf->data, buf->data_size);
    std::lock_guard<std::mutex> lock(mutex);
    if (!msg) {
      ++state.bad_messages;
      return;
    }
    ++state.statuses;
    if (msg->process != "odometry") return;
    std::ostringstream o;
    o << "odometry: lag " << msg->lag_s << " s, queue " << msg->queue_depth;
    for (int i = 0; i < msg->num_counters && i < 6; ++i)
      o << ", " << msg->counter_names[static_cast<std::size_t>(i)] << " "
        << msg->counter_values[static_cast<std::size_t>(i)];
    if (!msg->last_error.empty()) o << "; " << msg->last_error;
    state.odometry_status = o.str();
  }

  void onMapPoints(const lcm::ReceiveBuffer* buf, const std::string&) {
    const auto msg = ipc::decode<map_points_t>(buf->data, buf->data_size);
    std::lock_guard<std::mutex> lock(mutex);
    if (!msg || msg->num_values % 3 != 0 || msg->num_scan_values % 3 != 0) {
      ++state.bad_messages;
      return;
    }
    ++state.map_messages;
    // The current scan: its own points where the producer sends them (suma odometry, suma run
    // --view), else the message's points (a producer that sends the scan as the map points).
    state.current_scan.clear();
    state.current_scan_id = msg->scan_id;
    const std::vector<float>& scan = msg->scan_xyz.empty() ? msg->xyz : msg->scan_xyz;
    for (std::size_t i = 0; i + 2 < scan.size(); i += 3)
      state.current_scan.emplace_back(scan[i], scan[i + 1], scan[i + 2]);
    for (std::size_t i = 0; i + 2 < msg->xyz.size(); i += 3) {
      state.map_points.emplace_back(msg->xyz[i], msg->xyz[i + 1], msg->xyz[i + 2]);
      state.map_scans.push_back(static_cast<std::uint32_t>(msg->scan_id));
    }
    if (state.map_points.size() > max_map_points) {  // drop the oldest
      const auto drop = static_cast<std::ptrdiff_t>(state.map_points.size() - max_map_points);
      state.map_points.erase(state.map_points.begin(), state.map_points.begin() + drop);
      state.map_scans.erase(state.map_scans.begin(), state.map_scans.begin() + drop);
    }
  }

  void onEdge(const lcm::ReceiveBuffer* buf, const std::string& channel) {
    const auto msg = ipc::decode<pose_graph_edge_t>(buf->data, buf->data_size);
    std::lock_guard<std::mutex> lock(mutex);
    if (!msg) {
      ++state.bad_messages;
      return;
    }
    try {
      const ipc::WireEdge w = ipc::fromMessage(*msg, channel);
      if (w.edge.kind != PoseGraphEdge::Kind::Loop || !edge_seqs.insert(w.seq).second) return;
      state.loops.emplace_back(w.edge.from, w.edge.to);
    } catch (const InputError&) {
      ++state.bad_messages;
    }
  }

  void onCorrections(const lcm::ReceiveBuffer* buf, const std::string&) {
    const auto msg = ipc::decode<corrected_poses_t>(buf->data, buf->data_size);
    std::lock_guard<std::mutex> lock(mutex);
    if (!msg || msg->num_values != 7 * msg->num_poses) {
      ++state.bad_messages;
      return;
    }
    if (msg->graph_revision <= state.revision) return;  // stale: the deployment's own rule
    state.revision = msg->graph_revision;
    ++state.corrections;
    for (int i = 0; i < msg->num_poses; ++i) {
      const double* p = &msg->poses[7 * static_cast<std::size_t>(i)];
      state.positions[msg->scan_id[static_cast<std::size_t>(i)]] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
  }
};

LiveFeed::LiveFeed(const std::string& url, std::size_t max_map_points)
    : impl_(std::make_unique<Impl>(url, max_map_points)) {
  if (!impl_->lcm.good())
    throw Error("cannot open LCM '" + url + "' (docs/deployment.md: the multicast route)");
  impl_->lcm.subscribe(ipc::kPoseChannel, &Impl::onPose, impl_.get());
  impl_->lcm.subscribe(ipc::kStatusChannel, &Impl::onStatus, impl_.get());
  impl_->lcm.subscribe(ipc::kCorrectionsChannel, &Impl::onCorrections, impl_.get());
  impl_->lcm.subscribe(ipc::kMapPointsChannel, &Impl::onMapPoints, impl_.get());
  impl_->lcm.subscribe(ipc::kEdgeChannel, &Impl::onEdge, impl_.get());
}

LiveFeed::~LiveFeed() = default;

bool LiveFeed::poll(int timeout_ms) {
  if (ended_) return false;
  const int r = impl_->lcm.handleTimeout(timeout_ms);
  if (r < 0) ended_ = true;  // the end of a log file (or a broken provider)
  return r > 0;
}

LiveState LiveFeed::state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->state;
}

namespace {

/// pose_t.status (0 tracking, 1 degenerate, 2 lost, 3 frame-to-frame) as the run's status.
ScanStatus liveStatus(int s) {
  switch (s) {
    case 1:
      return ScanStatus::Degenerate;
    case 2:
      return ScanStatus::Lost;
    case 3:
      return ScanStatus::FrameToFrame;
    default:
      return ScanStatus::Tracking;
  }
}

}  // namespace

void liveToRun(const LiveState& live, RunData& run) {
  run.trajectory.clear();
  run.status.clear();
  run.loops.clear();
  std::unordered_map<std::int64_t, std::size_t> index;  // scan id -> place in the trajectory
  for (const auto& [id, p] : live.positions) {
    index.emplace(id, run.trajectory.size());
    run.trajectory.push_back(p);
    const auto it = live.status.find(id);
    run.status.push_back(liveStatus(it == live.status.end() ? 0 : it->second));
  }
  for (const auto& [from, to] : live.loops) {
    const auto a = index.find(from), b = index.find(to);
    if (a == index.end() || b == index.end()) continue;  // a pose not heard yet: drawn when it comes
    // The loop closer's edge runs from the old scan to the new one; the marks say new -> candidate.
    run.loops.push_back({std::max(a->second, b->second), std::min(a->second, b->second), true});
  }
  run.current_scan = live.current_scan;
}

}  // namespace suma::viewer
