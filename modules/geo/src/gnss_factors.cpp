#include "suma/geo/gnss_factors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "suma/graph/pose_graph.hpp"

namespace suma::geo {

std::vector<graph::PositionPrior> gnssPositionPriors(const Trajectory& poses, const Georeference& g,
                                                     const GeorefOptions& options,
                                                     const GnssFactorOptions& fo,
                                                     const std::vector<char>& use) {
  std::vector<graph::PositionPrior> out;
  if (poses.empty()) return out;
  // Where a fix has no accuracy: the rigid fit's own residual scale.
  const double rms_h = std::max(fo.min_sigma_m, g.residual_horizontal_rms_m / std::sqrt(2.0));
  const double rms_v = std::max(fo.min_sigma_m, g.residual_vertical_rms_m);
  const Eigen::Isometry3d T_map_enu = g.T_enu_map.inverse();
  const Eigen::Matrix3d R_me = T_map_enu.linear();
  for (std::size_t k = 0; k < g.residuals.size(); ++k) {
    const FixResidual& r = g.residuals[k];
    if (!use.empty() && (k >= use.size() || !use[k])) continue;
    const auto it = std::lower_bound(poses.begin(), poses.end(), r.timestamp_s,
                                     [](const StampedPose& p, double t) { return p.timestamp_s < t; });
    std::size_t i = static_cast<std::size_t>(it - poses.begin());
    if (i == poses.size() ||
        (i > 0 && r.timestamp_s - poses[i - 1].timestamp_s < poses[i].timestamp_s - r.timestamp_s))
      i = i == 0 ? 0 : i - 1;
    const auto T_t = interpolatePose(poses, r.timestamp_s, options.max_scan_gap_s);
    if (!T_t) continue;
    graph::PositionPrior p;
    p.id = static_cast<std::uint32_t>(i);
    // The antenna at the fix's time, in scan i's frame (the motion between them from the odometry).
    p.lever = poses[i].T_world_sensor.inverse() * (*T_t * options.T_sensor_gnss).translation();
    p.position = T_map_enu * r.fix_enu;
    const double sh = std::max(fo.min_sigma_m, std::isnan(r.sigma_h_m) ? rms_h : r.sigma_h_m);
    const double sv = std::max(fo.min_sigma_m, std::isnan(r.sigma_v_m) ? rms_v : r.sigma_v_m);
    const Eigen::Vector3d w(1 / (sh * sh), 1 / (sh * sh), 1 / (sv * sv));
    p.information = R_me * w.asDiagonal() * R_me.transpose();
    p.information = 0.5 * (p.information + p.information.transpose());
    out.push_back(p);
  }
  return out;
}

namespace {

double median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

std::vector<char> locallyConsistentFixes(const Georeference& g, const GeorefOptions& options, double window_s,
                                         std::size_t min_neighbours) {
  const std::vector<FixResidual>& rs = g.residuals;  // in time order (the fixes' order)
  std::vector<char> out(rs.size(), 0);
  const double scale = g.residual_horizontal_rms_m / std::sqrt(2.0);
  std::vector<double> ex, ny, up;
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < rs.size(); ++k) {
    while (lo < k && rs[lo].timestamp_s < rs[k].timestamp_s - window_s) ++lo;
    if (hi < k) hi = k;
    while (hi + 1 < rs.size() && rs[hi + 1].timestamp_s <= rs[k].timestamp_s + window_s) ++hi;
    ex.clear();
    ny.clear();
    up.clear();
    for (std::size_t j = lo; j <= hi; ++j) {
      if (j == k) continue;
      ex.push_back(rs[j].residual_enu.x());
      ny.push_back(rs[j].residual_enu.y());
      up.push_back(rs[j].residual_enu.z());
    }
    if (ex.size() < min_neighbours) {
      out[k] = rs[k].inlier ? 1 : 0;
      continue;
    }
    const Eigen::Vector3d d = rs[k].residual_enu - Eigen::Vector3d(median(ex), median(ny), median(up));
    const double sigma = std::isnan(rs[k].sigma_h_m) ? scale : rs[k].sigma_h_m;
    const double gate = std::max(options.inlier_threshold_m, options.inlier_sigmas * sigma);
    out[k] = d.head<2>().norm() <= gate && std::abs(d.z()) <= 2.0 * gate ? 1 : 0;
  }
  return out;
}

void OnlineGnssFactors::addFix(const GnssFix& fix) {
  const auto later = std::upper_bound(fixes_.begin(), fixes_.end(), fix.timestamp_s,
                                      [](double t, const GnssFix& f) { return t < f.timestamp_s; });
  fixes_.insert(later, fix);
}

std::optional<std::vector<graph::PositionPrior>> OnlineGnssFactors::priors(const Trajectory& poses) {
  if (fixes_.empty() || poses.size() < 2) {
    refusal_ = fixes_.empty() ? "no fixes yet" : "fewer than 2 scans";
    return std::nullopt;
  }
  try {
    georeference_ = estimateGeoreference(poses, fixes_, options_.georef);
  } catch (const GeorefError& e) {
    refusal_ = e.what();
    return std::nullopt;
  }
  ++estimates_;
  refusal_.clear();
  const std::vector<char> use = locallyConsistentFixes(*georeference_, options_.georef, options_.window_s);
  gated_out_ = static_cast<std::size_t>(std::count(use.begin(), use.end(), 0));
  return gnssPositionPriors(poses, *georeference_, options_.georef, options_.factors, use);
}

GnssFactorResult bendOntoGnss(const Trajectory& poses, const Georeference& g, const GeorefOptions& options,
                              const GnssFactorOptions& fo, bool all_fixes) {
  GnssFactorResult out;
  out.poses = poses;
  out.corrections.assign(poses.size(), Eigen::Isometry3d::Identity());
  if (poses.size() < 2) return out;
  graph::PoseGraph graph;
  for (std::size_t i = 0; i < poses.size(); ++i)
    graph.addPose(static_cast<std::uint32_t>(i), poses[i].T_world_sensor);
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(i);
    e.to = static_cast<std::uint32_t>(i + 1);
    e.kind = PoseGraphEdge::Kind::Odometry;
    e.T_from_to = poses[i].T_world_sensor.inverse() * poses[i + 1].T_world_sensor;
    const double step = e.T_from_to.translation().norm();
    const double st = fo.sigma_t_m + fo.sigma_t_per_m * step, sr = fo.sigma_r_rad + fo.sigma_r_per_m * step;
    Vector6d d;
    d << 1 / (st * st), 1 / (st * st), 1 / (st * st), 1 / (sr * sr), 1 / (sr * sr), 1 / (sr * sr);
    e.information = d.asDiagonal();
    graph.addEdge(e);
  }
  std::vector<char> use;
  if (!all_fixes) {
    use.reserve(g.residuals.size());
    for (const FixResidual& r : g.residuals) use.push_back(r.inlier ? 1 : 0);  // multipath stays out
  }
  for (const graph::PositionPrior& p : gnssPositionPriors(poses, g, options, fo, use)) {
    graph.addPositionPrior(p);
    ++out.factors;
  }
  // The fixes fix the frame (the rigid fit found them spread enough): the first scan moves too.
  graph.setHoldLowest(false);
  graph::OptimiseOptions oo;
  oo.prior_cauchy_c = fo.prior_cauchy_c;
  oo.max_iterations = fo.max_iterations;
  const graph::OptimiseResult res = graph.optimise(oo);
  out.stop = graph::toString(res.stop);
  for (std::size_t k = 0; k < graph.positionPriors().size(); ++k)
    out.downweighted += graph.priorWeight(k) < 0.1;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Isometry3d& T = graph.pose(static_cast<std::uint32_t>(i));
    out.corrections[i] = T * poses[i].T_world_sensor.inverse();
    out.max_correction_m =
        std::max(out.max_correction_m, (T.translation() - poses[i].T_world_sensor.translation()).norm());
    out.poses[i].T_world_sensor = T;
  }
  return out;
}

std::optional<std::string> gnssFactorsNeeded(const Georeference& g, double max_outlier_fraction,
                                             double max_residual_ratio) {
  const std::size_t paired = g.residuals.size();
  if (paired > 0 &&
      static_cast<double>(g.fixes_outliers) > max_outlier_fraction * static_cast<double>(paired)) {
    return std::to_string(g.fixes_outliers) + " of " + std::to_string(paired) +
           " fixes disagree with the rigid transform (the trajectory drifts)";
  }
  std::vector<double> sigmas;
  for (const FixResidual& r : g.residuals)
    if (r.inlier && !std::isnan(r.sigma_h_m)) sigmas.push_back(r.sigma_h_m);
  if (sigmas.empty()) return std::nullopt;
  std::nth_element(sigmas.begin(), sigmas.begin() + static_cast<std::ptrdiff_t>(sigmas.size() / 2),
                   sigmas.end());
  const double sigma = sigmas[sigmas.size() / 2], per_axis = g.residual_horizontal_rms_m / std::sqrt(2.0);
  if (per_axis > max_residual_ratio * sigma) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the rigid fit's residual (%.3f m per axis) exceeds %.1f x the fixes' accuracy (%.3f m)",
                  per_axis, max_residual_ratio, sigma);
    return std::string(buf);
  }
  return std::nullopt;
}

GnssFactorResult georeferenceWithGnssFactors(const Trajectory& poses, const std::vector<GnssFix>& fixes,
                                             const GeorefOptions& options, const GnssFactorOptions& fo) {
  Georeference g = estimateGeoreference(poses, fixes, options);
  auto inliers = [](const Georeference& x) {
    std::vector<double> t;
    for (const FixResidual& r : x.residuals)
      if (r.inlier) t.push_back(r.timestamp_s);
    return t;
  };
  GnssFactorResult out;
  for (int round = 1; round <= std::max(2, fo.max_rounds); ++round) {
    // The first round takes every paired fix in plain least squares: where the odometry drifted,
    // the rigid fit's gate also rejects good fixes, and a robust kernel would ignore the far ones.
    // The later rounds take the inliers of the rigid fit on the bent trajectory, under the kernel.
    GnssFactorOptions f = fo;
    if (round == 1) f.prior_cauchy_c = 1e6;
    out = bendOntoGnss(poses, g, options, f, round == 1);
    out.rounds = round;
    out.georeference = estimateGeoreference(out.poses, fixes, options);
    const bool same = inliers(out.georeference) == inliers(g);
    g = out.georeference;
    if (same && round >= 2) break;  // round 1 had every fix, the multipath ones too
  }
  return out;
}

}  // namespace suma::geo
