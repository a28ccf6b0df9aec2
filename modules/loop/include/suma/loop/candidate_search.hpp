#pragma once
// Paper step 4, the candidate search (host): which old scan the current one may close a loop with.
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "suma/loop/loop_config.hpp"

namespace suma::loop {

/// The travelled distance of every scan (from the odometry increments, so a pose-graph correction
/// does not change it) and the gates of the method.
class CandidateSearch {
 public:
  explicit CandidateSearch(const LoopConfig& config) : config_(config) {}

  /// Scan `id` (ids come in order, 0, 1, ...) moved by `step_m` since the previous one.
  void addScan(std::uint32_t id, double step_m);
  double travelled(std::uint32_t id) const { return travelled_.at(id); }

  /// The old scan nearest to `position` (world) that passes the gates for the current scan
  /// `current`, with poses from `pose_of(id)`; none when no old scan qualifies.
  template <typename PoseOf>
  std::optional<std::uint32_t> nearest(std::uint32_t current, const Eigen::Vector3d& position,
                                       const PoseOf& pose_of) const {
    std::optional<std::uint32_t> best;
    double best_d2 = config_.search_radius_m * config_.search_radius_m;
    const std::uint32_t last = lastEligible(current);
    for (std::uint32_t c = 0; c < last; ++c) {
      const double d2 = (pose_of(c).translation() - position).squaredNorm();
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = c;
      }
    }
    return best;
  }

 private:
  /// Scans [0, lastEligible) pass the age and travel gates for `current`.
  std::uint32_t lastEligible(std::uint32_t current) const;

  LoopConfig config_;
  std::vector<double> travelled_;
};

}  // namespace suma::loop
