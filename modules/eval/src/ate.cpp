#include "suma/eval/ate.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "suma/core/errors.hpp"
#include "suma/eval/statistics.hpp"

namespace suma::eval {

std::vector<Eigen::Vector3d> positions(const Trajectory& t) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(t.size());
  for (const StampedPose& s : t) p.push_back(s.T_world_sensor.translation());
  return p;
}

AteResult computeAte(const Trajectory& est, const Trajectory& gt, Alignment alignment) {
  if (est.size() != gt.size() || est.empty()) {
    throw Error("ATE: " + std::to_string(est.size()) + " estimated and " + std::to_string(gt.size()) +
                " ground-truth poses (need equal, non-zero counts)");
  }
  const std::vector<Eigen::Vector3d> p_est = positions(est), p_gt = positions(gt);
  AteResult r;
  r.alignment = alignment;
  r.est_to_gt = alignPoints(p_est, p_gt, alignment);
  double sq = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < p_est.size(); ++i) {
    const Eigen::Vector3d aligned = alignment == Alignment::kNone ? p_est[i] : r.est_to_gt.apply(p_est[i]);
    const double e = (aligned - p_gt[i]).norm();
    r.errors.push_back(e);
    sq += e * e;
    sum += e;
    r.max_m = std::max(r.max_m, e);
  }
  const double n = static_cast<double>(p_est.size());
  r.rmse_m = std::sqrt(sq / n);
  r.mean_m = sum / n;
  r.median_m = median(r.errors);
  return r;
}

}  // namespace suma::eval
