#include "suma/eval/association.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "suma/core/errors.hpp"

namespace suma::eval {

namespace {

void checkIncreasing(const Trajectory& t, const std::string& name) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i].timestamp_s > t[i - 1].timestamp_s)) {
      throw InputError(name, static_cast<std::int64_t>(i), "timestamps must increase to pair by time");
    }
  }
}

/// Index of the est pose nearest to time t (the earlier one on a tie); est is sorted, non-empty.
std::size_t nearest(const Trajectory& est, double t) {
  const auto it = std::lower_bound(est.begin(), est.end(), t,
                                   [](const StampedPose& p, double x) { return p.timestamp_s < x; });
  const std::size_t hi = static_cast<std::size_t>(it - est.begin());
  if (hi == 0) return 0;
  if (hi == est.size()) return hi - 1;
  return est[hi].timestamp_s - t < t - est[hi - 1].timestamp_s ? hi : hi - 1;
}

}  // namespace

PairedTrajectories pairByIndex(const Trajectory& est, const Trajectory& gt, const std::string& est_name,
                               const std::string& gt_name) {
  if (est.size() != gt.size()) {
    throw InputError(est_name, InputError::kNoFrame,
                     std::to_string(est.size()) + " poses, but the ground truth " + gt_name + " has " +
                         std::to_string(gt.size()) +
                         ": KITTI files are paired line by line and must have equal lengths");
  }
  if (est.empty()) throw InputError(est_name, InputError::kNoFrame, "no poses");
  PairedTrajectories p{est_name, gt_name, est, gt, est.size(), gt.size(), false, 0.0, 0.0};
  return p;
}

PairedTrajectories pairByTimestamp(const Trajectory& est, const Trajectory& gt, const std::string& est_name,
                                   const std::string& gt_name, double max_dt_s) {
  if (est.empty()) throw InputError(est_name, InputError::kNoFrame, "no poses");
  if (gt.empty()) throw InputError(gt_name, InputError::kNoFrame, "no poses");
  checkIncreasing(est, est_name);
  checkIncreasing(gt, gt_name);
  PairedTrajectories p;
  p.est_name = est_name;
  p.gt_name = gt_name;
  p.est_total = est.size();
  p.gt_total = gt.size();
  p.by_timestamp = true;
  p.max_dt_s = max_dt_s;
  for (const StampedPose& g : gt) {
    const StampedPose& e = est[nearest(est, g.timestamp_s)];
    const double dt = std::abs(e.timestamp_s - g.timestamp_s);
    if (!(dt <= max_dt_s)) continue;
    p.est.push_back(e);
    p.gt.push_back(g);
    p.worst_dt_s = std::max(p.worst_dt_s, dt);
  }
  if (p.gt.size() < 2) {
    std::ostringstream msg;
    msg << "only " << p.gt.size() << " of " << gt.size() << " ground-truth poses (" << gt_name
        << ") have an estimated pose within " << max_dt_s << " s (est times " << est.front().timestamp_s
        << " .. " << est.back().timestamp_s << ", gt times " << gt.front().timestamp_s << " .. "
        << gt.back().timestamp_s << "): do both use the same clock? (--max-dt widens the bound)";
    throw InputError(est_name, InputError::kNoFrame, msg.str());
  }
  return p;
}

}  // namespace suma::eval
