#pragma once
// End-point drift: where the estimate ends up, relative to the ground truth, when both start from
// the same first pose.
#include "suma/core/trajectory.hpp"

namespace suma::eval {

struct EndDrift {
  double path_length_m = 0;  ///< distance travelled along the ground truth
  double end_error_m = 0;    ///< |p_est[last] - p_gt[last]| with est's first pose moved onto gt's
  /// end_error_m as a percentage of path_length_m (NaN for a path of length 0).
  double percent() const;
};

/// est[i] and gt[i] must be the same instant (equal sizes, >= 1 pose).
EndDrift computeEndDrift(const Trajectory& est, const Trajectory& gt);

}  // namespace suma::eval
