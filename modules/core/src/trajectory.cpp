#include "suma/core/trajectory.hpp"

#include <algorithm>

namespace suma {

Eigen::Isometry3d interpolatePose(const StampedPose& a, const StampedPose& b, double t) {
  const double dt = b.timestamp_s - a.timestamp_s;
  if (!(dt > 0.0)) return a.T_world_sensor;
  const double s = std::clamp((t - a.timestamp_s) / dt, 0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond q0(a.T_world_sensor.linear()), q1(b.T_world_sensor.linear());
  T.linear() = q0.slerp(s, q1).toRotationMatrix();
  T.translation() = (1.0 - s) * a.T_world_sensor.translation() + s * b.T_world_sensor.translation();
  return T;
}

Trajectory posesAtTimes(const Trajectory& poses, const std::vector<double>& times) {
  Trajectory out;
  out.reserve(times.size());
  if (poses.empty()) return out;
  for (const double t : times) {
    const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                     [](const StampedPose& p, double v) { return p.timestamp_s < v; });
    if (it == poses.end()) {
      out.push_back({t, poses.back().T_world_sensor});
    } else if (it->timestamp_s == t || it == poses.begin()) {
      out.push_back({t, it->T_world_sensor});
    } else {
      out.push_back({t, interpolatePose(*(it - 1), *it, t)});
    }
  }
  return out;
}

}  // namespace suma
