#include "suma/graph/background_optimiser.hpp"

#include <algorithm>
#include <utility>

#include "suma/core/errors.hpp"

namespace suma::graph {

namespace {

// The estimates with a published result applied: the optimised poses for the snapshot, the later
// ones carried along rigidly with the snapshot's last pose.
std::vector<Eigen::Isometry3d> applyResult(const std::vector<Eigen::Isometry3d>& estimates,
                                           const std::vector<Eigen::Isometry3d>& optimised) {
  std::vector<Eigen::Isometry3d> out = estimates;
  const std::size_t n = optimised.size();
  if (n == 0) return out;
  std::copy(optimised.begin(), optimised.end(), out.begin());
  carryAlong(out, estimates, n - 1);
  return out;
}

}  // namespace

void carryAlong(std::vector<Eigen::Isometry3d>& poses, const std::vector<Eigen::Isometry3d>& estimates,
                std::size_t last) {
  const Eigen::Isometry3d carry = poses[last] * estimates[last].inverse(Eigen::Isometry);
  for (std::size_t k = last + 1; k < poses.size(); ++k) poses[k] = orthonormalised(carry * estimates[k]);
}

BackgroundOptimiser::BackgroundOptimiser(const OptimiseOptions& options) : BackgroundOptimiser(options, {}) {}

BackgroundOptimiser::BackgroundOptimiser(const OptimiseOptions& options, OptimisationHook on_optimise)
    : options_(options), on_optimise_(std::move(on_optimise)) {
  worker_ = std::thread([this] { run(); });
}

BackgroundOptimiser::~BackgroundOptimiser() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void BackgroundOptimiser::setOptions(const OptimiseOptions& options) {
  std::lock_guard<std::mutex> lock(mutex_);
  options_ = options;
}

void BackgroundOptimiser::addPose(std::uint32_t id, const Eigen::Isometry3d& T_world) {
  PoseGraph::checkPose(id, T_world);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(id);
  if (it != index_.end()) {
    estimates_[it->second] = T_world;
    return;
  }
  index_.emplace(id, order_.size());
  order_.push_back(id);
  estimates_.push_back(T_world);
}

void BackgroundOptimiser::addEdge(const PoseGraphEdge& edge) {
  PoseGraph::checkEdge(edge);
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::uint32_t id : {edge.from, edge.to}) {
    if (index_.count(id) == 0) {
      throw Error("pose graph: edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                  " refers to unknown pose " + std::to_string(id));
    }
  }
  new_edges_.push_back(edge);
  ++num_edges_;
}

void BackgroundOptimiser::setPositionPriors(std::vector<PositionPrior> priors) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const PositionPrior& p : priors) {
    if (index_.count(p.id) == 0)
      throw Error("pose graph: position prior on unknown pose " + std::to_string(p.id));
    if (!p.lever.allFinite() || !p.position.allFinite() || !p.information.allFinite())
      throw Error("pose graph: position prior on pose " + std::to_string(p.id) + ": not finite");
  }
  priors_ = std::move(priors);
}

void BackgroundOptimiser::requestOptimisation() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_ = true;
    ++stats_.requests;
  }
  wake_.notify_one();
}

void BackgroundOptimiser::requestOptimisationAndWaitForSnapshot() {
  std::unique_lock<std::mutex> lock(mutex_);
  // A snapshot already requested and not taken yet is taken together with this one's.
  const std::uint64_t target = snapshots_ + 1;
  requested_ = true;
  ++stats_.requests;
  wake_.notify_one();
  idle_.wait(lock, [&] { return snapshots_ >= target || stop_.load(); });
}

void BackgroundOptimiser::rethrowLocked() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> BackgroundOptimiser::takeCorrections() {
  std::lock_guard<std::mutex> lock(mutex_);
  rethrowLocked();
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
  if (!published_) return out;
  estimates_ = applyResult(estimates_, published_->poses);
  published_.reset();
  out.reserve(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) out.emplace_back(order_[k], estimates_[k]);
  return out;
}

void BackgroundOptimiser::waitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return !busy_ && !requested_; });
  rethrowLocked();
}

std::optional<OptimiseResult> BackgroundOptimiser::lastResult() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_result_;
}

BackgroundStats BackgroundOptimiser::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::size_t BackgroundOptimiser::numPoses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return order_.size();
}

std::size_t BackgroundOptimiser::numEdges() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return num_edges_;
}

std::size_t BackgroundOptimiser::numPositionPriors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return priors_.size();
}

std::vector<double> BackgroundOptimiser::lastPriorWeights() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return prior_weights_;
}

void BackgroundOptimiser::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_.load() || requested_; });
    if (stop_) break;
    requested_ = false;
    busy_ = true;
    // Snapshot under the lock: the poses (starting from a result not taken yet, if any: a better
    // initial guess, which does not change the caller's frame) and the edges the worker's graph
    // does not have yet.
    const std::vector<std::uint32_t> ids = order_;
    const std::vector<Eigen::Isometry3d> initial =
        published_ ? applyResult(estimates_, published_->poses) : estimates_;
    std::vector<PoseGraphEdge> new_edges;
    new_edges.swap(new_edges_);
    const std::vector<PositionPrior> priors = priors_;
    OptimiseOptions options = options_;
    options.cancel = &stop_;
    ++snapshots_;
    idle_.notify_all();  // requestOptimisationAndWaitForSnapshot()
    lock.unlock();

    std::optional<OptimiseResult> result;
    std::vector<Eigen::Isometry3d> optimised;
    std::vector<double> weights;
    std::exception_ptr error;
    std::size_t edges_added = 0;
    try {
      if (on_optimise_) on_optimise_(stop_);
      for (std::size_t k = 0; k < ids.size(); ++k) graph_.addPose(ids[k], initial[k]);
      for (const PoseGraphEdge& e : new_edges) {
        graph_.addEdge(e);
        ++edges_added;
      }
      new_edges = {};                // in the graph now: not held twice while it optimises
      graph_.clearPositionPriors();  // the caller's latest set (each GNSS estimate replaces them)
      for (const PositionPrior& p : priors) graph_.addPositionPrior(p);
      result = graph_.optimise(options);
      optimised.reserve(ids.size());
      for (const std::uint32_t id : ids) optimised.push_back(graph_.pose(id));
      weights.reserve(priors.size());
      for (std::size_t k = 0; k < priors.size(); ++k) weights.push_back(graph_.priorWeight(k));
    } catch (...) {
      error = std::current_exception();
    }

    lock.lock();
    if (error) {
      error_ = error;
      // The edges the graph did not take wait for the next snapshot, ahead of the newer ones.
      if (edges_added < new_edges.size()) {
        new_edges_.insert(new_edges_.begin(), new_edges.begin() + static_cast<std::ptrdiff_t>(edges_added),
                          new_edges.end());
      }
    } else if (result && !result->cancelled) {
      published_ = Published{std::move(optimised)};
      prior_weights_ = std::move(weights);
      ++stats_.optimisations;
      stats_.total_ms += result->time_ms;
      stats_.last_ms = result->time_ms;
      last_result_ = std::move(result);
    }
    busy_ = false;
    idle_.notify_all();
  }
  busy_ = false;
  idle_.notify_all();
}

}  // namespace suma::graph
