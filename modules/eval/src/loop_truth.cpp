#include "suma/eval/loop_truth.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/units.hpp"

namespace suma::eval {

Eigen::Isometry3d relativePoseError(const Trajectory& truth, std::size_t from, std::size_t to,
                                    const Eigen::Isometry3d& T_from_to) {
  const Eigen::Isometry3d T_truth = truth[from].T_world_sensor.inverse() * truth[to].T_world_sensor;
  return T_truth.inverse() * T_from_to;
}

RelativePoseCheck checkRelativePoses(const std::vector<RelativePose>& measured, const Trajectory& truth,
                                     double off_m, double off_deg) {
  RelativePoseCheck c;
  for (const RelativePose& m : measured) {
    if (m.from >= truth.size() || m.to >= truth.size()) continue;
    const Eigen::Isometry3d err = relativePoseError(truth, m.from, m.to, m.T_from_to);
    const double e_m = err.translation().norm();
    const double e_deg = rad2deg(Eigen::AngleAxisd(err.linear()).angle());
    ++c.checked;
    if (e_m > off_m || e_deg > off_deg) ++c.off;
    if (e_m > c.worst_m || c.checked == 1) {
      c.worst_m = e_m;
      c.worst_from = m.from;
      c.worst_to = m.to;
    }
    c.worst_deg = std::max(c.worst_deg, e_deg);
  }
  return c;
}

}  // namespace suma::eval
