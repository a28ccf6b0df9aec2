#include "suma/eval/segment_metric.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "suma/core/errors.hpp"

namespace suma::eval {

namespace {

struct Relative {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

/// inv(P_first) * P_last, written out so that equal inputs give bit-identical outputs.
Relative relative(const Eigen::Isometry3d& P_first, const Eigen::Isometry3d& P_last) {
  const Eigen::Matrix3d Rt = P_first.linear().transpose();
  return {Rt * P_last.linear(), Rt * (P_last.translation() - P_first.translation())};
}

double mean(double sum, std::size_t n) {
  return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

/// Pooled means over all segments, and the means of each length.
void summarise(SegmentMetric& m) {
  double t_sum = 0.0, r_sum = 0.0;
  Eigen::Vector3d xyz_sum = Eigen::Vector3d::Zero();
  for (const SegmentError& s : m.segments) {
    t_sum += s.t_err;
    r_sum += s.r_err;
    xyz_sum += s.t_err_xyz;
  }
  m.t_err = mean(t_sum, m.segments.size());
  m.r_err = mean(r_sum, m.segments.size());
  for (int k = 0; k < 3; ++k) m.t_err_xyz[k] = mean(xyz_sum[k], m.segments.size());
  for (double len : m.options.lengths_m) {
    LengthRow row;
    row.length_m = len;
    double t = 0.0, r = 0.0;
    for (const SegmentError& s : m.segments) {
      if (s.length_m != len) continue;
      ++row.segments;
      t += s.t_err;
      r += s.r_err;
    }
    row.t_err = mean(t, row.segments);
    row.r_err = mean(r, row.segments);
    m.per_length.push_back(row);
  }
}

}  // namespace

void SegmentOptions::validate() const {
  if (lengths_m.empty()) throw ConfigError("segment metric: no segment lengths given");
  for (double l : lengths_m) {
    if (!(std::isfinite(l) && l > 0.0)) {
      throw ConfigError("segment metric: length " + std::to_string(l) + " m is not a positive number");
    }
  }
  if (step == 0) throw ConfigError("segment metric: step must be at least 1 frame");
}

double SegmentMetric::degPer100m(double r_err) { return r_err * (180.0 / M_PI) * 100.0; }

std::vector<double> trajectoryDistances(const Trajectory& gt) {
  std::vector<double> dist(gt.empty() ? 0 : 1, 0.0);
  for (std::size_t i = 1; i < gt.size(); ++i) {
    dist.push_back(dist.back() +
                   (gt[i].T_world_sensor.translation() - gt[i - 1].T_world_sensor.translation()).norm());
  }
  return dist;
}

std::optional<std::size_t> lastFrameOfSegment(const std::vector<double>& dist, std::size_t first,
                                              double length_m) {
  if (first >= dist.size()) return std::nullopt;
  // dist never decreases: the first element > dist[first] + length is an upper bound.
  const auto it =
      std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(first), dist.end(), dist[first] + length_m);
  if (it == dist.end()) return std::nullopt;
  return static_cast<std::size_t>(it - dist.begin());
}

double rotationAngle(const Eigen::Matrix3d& R) {
  const double s = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}

SegmentError segmentError(const Trajectory& est, const Trajectory& gt, std::size_t first, std::size_t last,
                          double length_m) {
  const Relative g = relative(gt[first].T_world_sensor, gt[last].T_world_sensor);
  const Relative e = relative(est[first].T_world_sensor, est[last].T_world_sensor);
  // Error E = inv(G) * D = (Rg^T Re, Rg^T (te - tg)); |Rg^T x| = |x|, so t_err needs no rotation.
  // E(i, j) = Rg.col(i) . Re.col(j): for G = D the matrix is then exactly symmetric (a.b == b.a
  // bit for bit), its axis part exactly 0 and the angle exactly 0.
  Eigen::Matrix3d E;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) E(i, j) = g.R.col(i).dot(e.R.col(j));
  }
  SegmentError s;
  s.first = first;
  s.last = last;
  s.length_m = length_m;
  s.t_err = (e.t - g.t).norm() / length_m;
  s.t_err_xyz = g.R.transpose() * (e.t - g.t) / length_m;
  s.r_err = rotationAngle(E) / length_m;
  return s;
}

SegmentMetric computeSegmentMetric(const Trajectory& est, const Trajectory& gt,
                                   const SegmentOptions& options) {
  options.validate();
  if (est.size() != gt.size()) {
    throw Error("segment metric: " + std::to_string(est.size()) + " estimated poses but " +
                std::to_string(gt.size()) + " ground-truth poses (pair them first)");
  }
  SegmentMetric m;
  m.options = options;
  const std::vector<double> dist = trajectoryDistances(gt);
  for (std::size_t first = 0; first < gt.size(); first += options.step) {
    for (double len : options.lengths_m) {
      if (const auto last = lastFrameOfSegment(dist, first, len))
        m.segments.push_back(segmentError(est, gt, first, *last, len));
    }
  }
  summarise(m);
  return m;
}

}  // namespace suma::eval
