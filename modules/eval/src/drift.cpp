#include "suma/eval/drift.hpp"

#include <limits>
#include <string>

#include "suma/core/errors.hpp"
#include "suma/eval/segment_metric.hpp"

namespace suma::eval {

double EndDrift::percent() const {
  return path_length_m > 0.0 ? 100.0 * end_error_m / path_length_m : std::numeric_limits<double>::quiet_NaN();
}

EndDrift computeEndDrift(const Trajectory& est, const Trajectory& gt) {
  if (est.size() != gt.size() || est.empty()) {
    throw Error("end drift: " + std::to_string(est.size()) + " estimated and " + std::to_string(gt.size()) +
                " ground-truth poses (need equal, non-zero counts)");
  }
  // With est' = G_0 inv(E_0) E: p'_last - g_last = R_g0 (R_e0^T (e_last - e_0) - R_g0^T (g_last - g_0)).
  // The norm drops R_g0; each side is the end position seen from its own first pose.
  const auto fromFirst = [](const Trajectory& t) {
    const Eigen::Isometry3d& first = t.front().T_world_sensor;
    return Eigen::Vector3d(first.linear().transpose() *
                           (t.back().T_world_sensor.translation() - first.translation()));
  };
  EndDrift d;
  d.path_length_m = trajectoryDistances(gt).back();
  d.end_error_m = (fromFirst(est) - fromFirst(gt)).norm();
  return d;
}

}  // namespace suma::eval
