#pragma once
// A pose graph optimised on its own thread: the tracking thread feeds poses and edges (cheap, never
// waits for an optimisation), asks for optimisations, and picks up corrected poses when they exist.
//
// Frames: every pose the caller adds is in the caller's current frame. The caller's frame changes
// exactly when takeCorrections() returns a non-empty list: from then on its odometry continues from
// the corrected poses. Poses added after the snapshot an optimisation ran on are carried along
// rigidly with the last pose of that snapshot,
//   T_corr(k) = T_opt(last) T_cur(last)^-1 T_cur(k),
// T_cur the estimates held when the corrections are taken (the values added, unless an earlier
// correction moved them), and the held estimates become the corrected ones, so that the next
// optimisation starts from them.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include "suma/graph/pose_graph.hpp"

namespace suma::graph {

/// The corrections' rule for the poses an optimisation did not know: `poses[0..last]` hold the
/// corrected poses (the rest still `estimates`), and every pose after `last` is carried along
/// rigidly with it: poses[k] = (poses[last] estimates[last]^-1) estimates[k]. The in-process
/// optimiser and the LCM link (deploy::LcmGraphLink) apply corrections by it.
void carryAlong(std::vector<Eigen::Isometry3d>& poses, const std::vector<Eigen::Isometry3d>& estimates,
                std::size_t last);

struct BackgroundStats {
  std::size_t requests = 0;       ///< requestOptimisation() calls
  std::size_t optimisations = 0;  ///< optimisations run to the end (published)
  double total_ms = 0.0;          ///< their optimise() time, summed
  double last_ms = 0.0;
};

class BackgroundOptimiser {
 public:
  /// Options are checked by the first optimisation (an invalid one surfaces as its error).
  explicit BackgroundOptimiser(const OptimiseOptions& options = {});
  /// Called on the worker thread at the start of every optimisation (after its snapshot, before the
  /// solve, with no lock held), with the flag that cancels it. A hook that blocks holds an
  /// optimisation in progress for as long as it likes: the tests prove with it that feeding never
  /// waits and that the destructor cancels.
  using OptimisationHook = std::function<void(const std::atomic<bool>& cancel)>;
  BackgroundOptimiser(const OptimiseOptions& options, OptimisationHook on_optimise);
  /// Cancels an optimisation in progress (at its next iteration), drops pending requests, joins.
  ~BackgroundOptimiser();
  BackgroundOptimiser(const BackgroundOptimiser&) = delete;
  BackgroundOptimiser& operator=(const BackgroundOptimiser&) = delete;

  /// Used from the next optimisation on (its `cancel` is replaced by the optimiser's own).
  void setOptions(const OptimiseOptions& options);
  /// A new pose (or a new estimate of a known one) in the caller's current frame. Throws
  /// suma::Error for a non-finite or non-rigid pose.
  void addPose(std::uint32_t id, const Eigen::Isometry3d& T_world);
  /// Throws suma::Error as PoseGraph::addEdge does (unknown pose, bad information).
  void addEdge(const PoseGraphEdge& edge);
  /// Replaces the position priors (GNSS factors) of the next optimisations; an empty list removes
  /// them. Throws suma::Error for a prior on an unknown pose or with bad values (as
  /// PoseGraph::addPositionPrior). Poses and edges are not touched; the gauge stays the lowest pose.
  void setPositionPriors(std::vector<PositionPrior> priors);
  /// The worker snapshots the graph and optimises it; a request while it is busy runs once after.
  void requestOptimisation();
  /// The same, and returns once the worker has taken the snapshot of this request (so that what is
  /// added afterwards is not in it: the optimisation's input does not depend on thread timing).
  void requestOptimisationAndWaitForSnapshot();
  /// When a new result was published since the last call: (id, corrected T_world) of every pose
  /// added so far, in insertion order; else empty. Rethrows (once) an error of the worker.
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections();
  /// Blocks until no optimisation runs or is requested; rethrows (once) an error of the worker.
  void waitIdle();

  std::optional<OptimiseResult> lastResult() const;
  BackgroundStats stats() const;
  std::size_t numPoses() const;
  std::size_t numEdges() const;
  std::size_t numPositionPriors() const;
  /// Robust weights of the priors in the last published optimisation (empty before one ran with priors).
  std::vector<double> lastPriorWeights() const;

 private:
  void run();
  void rethrowLocked();

  // A result waiting for takeCorrections().
  struct Published {
    std::vector<Eigen::Isometry3d> poses;  // for order_[0 .. poses.size())
  };

  mutable std::mutex mutex_;
  std::condition_variable wake_;  // worker: a request or stop
  std::condition_variable idle_;  // waitIdle(): the worker went idle
  OptimiseOptions options_;
  // The caller's view: estimates in insertion order.
  std::unordered_map<std::uint32_t, std::size_t> index_;
  std::vector<std::uint32_t> order_;
  std::vector<Eigen::Isometry3d> estimates_;
  // The edges added since the worker's last snapshot: its graph holds all the others (one copy of
  // each edge in the process, not two: docs/decisions.md 99).
  std::vector<PoseGraphEdge> new_edges_;
  std::size_t num_edges_ = 0;  // added in all
  std::vector<PositionPrior> priors_;
  std::vector<double> prior_weights_;  // of the last published optimisation
  std::optional<Published> published_;
  std::optional<OptimiseResult> last_result_;
  BackgroundStats stats_;
  std::exception_ptr error_;
  bool requested_ = false;
  bool busy_ = false;
  std::uint64_t snapshots_ = 0;  // taken by the worker so far
  std::atomic<bool> stop_{false};
  const OptimisationHook on_optimise_;
  // Worker-only state (no lock needed): its graph persists so that the symbolic analysis is reused
  // when the structure did not change.
  PoseGraph graph_;
  std::thread worker_;  // last: started once everything above exists
};

}  // namespace suma::graph
