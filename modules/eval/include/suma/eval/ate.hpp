#pragma once
// Absolute trajectory error: the distance between each estimated position, after one alignment of
// the whole estimate onto the ground truth by positions, and its ground-truth position.
#include <cstddef>
#include <vector>

#include "suma/core/trajectory.hpp"
#include "suma/eval/alignment.hpp"

namespace suma::eval {

struct AteResult {
  Alignment alignment = Alignment::kSe3;
  Similarity est_to_gt;        ///< the alignment applied to the estimate
  std::vector<double> errors;  ///< per pose, metres
  double rmse_m = 0, mean_m = 0, median_m = 0, max_m = 0;
};

/// est[i] and gt[i] must be the same instant (equal sizes, >= 1 pose).
AteResult computeAte(const Trajectory& est, const Trajectory& gt, Alignment alignment = Alignment::kSe3);

/// Positions of a trajectory.
std::vector<Eigen::Vector3d> positions(const Trajectory& t);

}  // namespace suma::eval
