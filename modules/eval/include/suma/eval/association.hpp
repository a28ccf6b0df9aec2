#pragma once
// Pairs an estimate with its ground truth, pose by pose: by index (KITTI files, equal lengths) or by
// timestamp (TUM files: each ground-truth pose takes the nearest estimated timestamp within a bound).
#include <cstddef>
#include <string>

#include "suma/core/trajectory.hpp"

namespace suma::eval {

/// est[i] and gt[i] are the same instant.
struct PairedTrajectories {
  std::string est_name, gt_name;  ///< file names, for messages and reports
  Trajectory est, gt;
  std::size_t est_total = 0, gt_total = 0;  ///< poses in the inputs, before pairing
  bool by_timestamp = false;
  double max_dt_s = 0;    ///< by timestamp: the bound used
  double worst_dt_s = 0;  ///< by timestamp: the largest |t_est - t_gt| of the pairs
};

/// Pairs pose i with pose i. Different lengths throw InputError naming both files and counts.
PairedTrajectories pairByIndex(const Trajectory& est, const Trajectory& gt, const std::string& est_name,
                               const std::string& gt_name);

/// Each gt pose with the est pose of the nearest timestamp (the earlier one on a tie), kept when
/// |dt| <= max_dt_s (as evo's nearest-time association). Fewer than 2 pairs throw InputError.
PairedTrajectories pairByTimestamp(const Trajectory& est, const Trajectory& gt, const std::string& est_name,
                                   const std::string& gt_name, double max_dt_s);

}  // namespace suma::eval
