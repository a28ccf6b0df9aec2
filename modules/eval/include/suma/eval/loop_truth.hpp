#pragma once
// Loop closures against a ground truth: how far each confirmed loop's relative pose is from the
// reference's, so that a run on a drive with ground truth says whether any loop was false.
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/trajectory.hpp"

namespace suma::eval {

/// A measured relative pose: T_from_to maps points of scan `to` into scan `from`.
struct RelativePose {
  std::size_t from = 0, to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
};

struct RelativePoseCheck {
  std::size_t checked = 0;                   ///< measurements whose two scans the reference has
  std::size_t off = 0;                       ///< more than off_m or off_deg from the reference: false loops
  double worst_m = 0.0, worst_deg = 0.0;     ///< the largest translation and rotation errors (each its own)
  std::size_t worst_from = 0, worst_to = 0;  ///< the measurement with the largest translation error
};

/// (truth[from]^-1 truth[to])^-1 T_from_to: identity when the measurement is the truth's relative pose.
Eigen::Isometry3d relativePoseError(const Trajectory& truth, std::size_t from, std::size_t to,
                                    const Eigen::Isometry3d& T_from_to);

/// Compares each measurement with truth[from]^-1 truth[to] (truth: one pose per scan); a scan the
/// reference does not have is left out of `checked`.
RelativePoseCheck checkRelativePoses(const std::vector<RelativePose>& measured, const Trajectory& truth,
                                     double off_m = 0.5, double off_deg = 2.0);

}  // namespace suma::eval
