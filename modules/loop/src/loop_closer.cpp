#include "suma/loop/loop_closer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "suma/core/units.hpp"

namespace suma::loop {

const char* toString(LoopEvent::Kind k) {
  switch (k) {
    case LoopEvent::Kind::Hypothesis:
      return "hypothesis";
    case LoopEvent::Kind::Confirmed:
      return "confirmed";
    case LoopEvent::Kind::Rejected:
      return "rejected";
  }
  return "?";
}

const char* toString(Guess g) {
  switch (g) {
    case Guess::Odometry:
      return "odometry";
    case Guess::RotationOnly:
      return "rotation_only";
    case Guess::HalfTranslation:
      return "half_translation";
    case Guess::Prediction:
      return "prediction";
  }
  return "?";
}

namespace {

odometry::OdometryConfig loopIcpConfig(odometry::OdometryConfig c, const LoopConfig& l) {
  c.max_iterations = l.max_icp_iterations;
  return c;
}

// The loop edge of an alignment of scan `scan` against old scan `candidate`.
PoseGraphEdge loopEdge(std::uint32_t candidate, std::uint32_t scan, const odometry::IcpResult& icp) {
  PoseGraphEdge e;
  e.from = candidate;
  e.to = scan;
  e.kind = PoseGraphEdge::Kind::Loop;
  e.T_from_to = icp.T_model_data;
  e.information = icp.information;
  return e;
}

double angleDeg(const Eigen::Isometry3d& T) { return rad2deg(Eigen::AngleAxisd(T.linear()).angle()); }

std::string fmt(const char* what, double value, const char* op, double limit) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %.3g %s %.3g", what, value, op, limit);
  return buf;
}

}  // namespace

LoopCloser::LoopCloser(const gpu::Context& ctx, const SensorGeometry& model_geometry,
                       const LoopConfig& config, const odometry::OdometryConfig& odometry,
                       const mapping::ModelRenderer& renderer)
    : config_(config),
      pixels_(static_cast<std::uint32_t>(model_geometry.width * model_geometry.height)),
      renderer_(renderer),
      search_(config),
      compose_(ctx),
      icp_(ctx, model_geometry, loopIcpConfig(odometry, config)),
      old_view_(ctx, model_geometry, "old map view"),
      composed_vertices_(ctx, std::size_t{pixels_} * 16, gpu::MemoryUsage::DeviceLocal, "composed vertices"),
      composed_normals_(ctx, std::size_t{pixels_} * 16, gpu::MemoryUsage::DeviceLocal, "composed normals"),
      cmd_(ctx),
      timer_(ctx, 4) {}

LoopOutput LoopCloser::process(const mapping::SurfelMap& map, const LoopInput& in) {
  LoopOutput out;
  cost_ = {};
  search_.addScan(in.scan, in.step_m);
  if (!config_.enabled) return out;
  if (!in.tracked) {
    searching_.reset();  // its next guess needs a tracked scan; the next search starts afresh
    if (pending_) {
      LoopEvent e;
      e.scan = in.scan;
      e.candidate = pending_->candidate;
      e.stage = "verify";
      e.reason = "tracking lost during verification";
      events_.push_back(e);
      pending_.reset();
    }
    return out;
  }
  if (pending_) {
    verify(map, in, out);
  } else if (searching_) {
    continueDetection(map, in, out);
  } else if (in.scan >= next_search_) {
    detect(map, in, out);
  }
  return out;
}

void LoopCloser::skip(std::uint32_t scan, double step_m) {
  search_.addScan(scan, step_m);
  searching_.reset();
  if (!pending_) return;
  LoopEvent e;
  e.scan = scan;
  e.candidate = pending_->candidate;
  e.stage = "verify";
  e.reason = "scan skipped during verification";
  events_.push_back(e);
  pending_.reset();
}

void LoopCloser::renderOld(const mapping::SurfelMap& map, const Eigen::Isometry3d& T_world_view,
                           std::uint32_t candidate, std::uint32_t active_since, LoopOutput& out) {
  mapping::RenderRequest req;
  req.T_world_view = T_world_view;
  req.mode = mapping::RenderMode::Inactive;
  req.active_since = active_since;
  if (const std::uint32_t w = config_.old_view_window_scans; w > 0) {
    req.window_lo = candidate > w ? candidate - w : 0u;
    req.window_hi = candidate + w;  // cannot wrap: scan indices stay far below 2^32 - w
  }
  // The view holds exactly this request's surfels when it was rendered for the same pose and the
  // same window of lifetimes (the inactive bound active_since - 1 clipped by it) and no pose was
  // corrected since: inactive surfels are not updated, so a later guess of the same detection
  // reuses it (decision 111). Compaction moving slots leaves the vertices and normals the alignment
  // reads; a surfel that maintain or an offload removed in between stays in the view for that scan.
  const std::uint32_t hi = active_since == 0 ? 0u : std::min(req.window_hi, active_since - 1);
  if (old_view_key_ && old_view_key_->lo == req.window_lo && old_view_key_->hi == hi &&
      old_view_key_->pose_revision == map.poseRevision() &&
      old_view_key_->T_world_view.matrix() == T_world_view.matrix()) {
    ++cost_.reused_views;
    return;
  }
  const double ms =
      gpu::submitTimed(cmd_, timer_, "render_old", [&] { renderer_.record(cmd_, map, req, old_view_); });
  out.gpu_ms += ms;
  cost_.render_ms += ms;
  cost_.render_slots += old_view_.blockList().slots(map.size());
  ++cost_.renders;
  old_view_key_ = OldViewKey{T_world_view, req.window_lo, hi, map.poseRevision()};
}

LoopCloser::Alignment LoopCloser::align(const LoopInput& in, const Eigen::Isometry3d& T_guess, Guess guess,
                                        LoopOutput& out) {
  Alignment a;
  a.icp = icp_.solve(*in.data_vertices, *in.data_normals, old_view_.vertices, old_view_.normals, T_guess);
  out.gpu_ms += a.icp.gpu_ms;
  ++cost_.alignments;
  cost_.align_ms += a.icp.gpu_ms;
  a.scores.guess = guess;
  a.scores.iterations = a.icp.iterations;
  a.scores.inlier_ratio = a.icp.inlierRatio();
  a.scores.rms_m = a.icp.rms_residual_m;
  return a;
}

LoopEvent LoopCloser::event(std::uint32_t scan, std::uint32_t candidate, const char* stage,
                            const Alignment& a) const {
  LoopEvent e;
  e.scan = scan;
  e.candidate = candidate;
  e.stage = stage;
  e.T_candidate_scan = a.icp.T_model_data;
  e.scores = a.scores;
  e.cost = cost_;
  return e;
}

void LoopCloser::setCorrection(const mapping::SurfelMap& map, std::uint32_t candidate, std::uint32_t scan,
                               Alignment& a) const {
  const Eigen::Isometry3d odometry_offset = map.pose(candidate).inverse() * map.pose(scan);
  const Eigen::Isometry3d correction = odometry_offset.inverse() * a.icp.T_model_data;
  a.scores.correction_m = correction.translation().norm();
  a.scores.correction_deg = angleDeg(correction);
  a.scores.drift_budget_m =
      config_.drift_min_m + config_.drift_fraction * (search_.travelled(scan) - search_.travelled(candidate));
}

std::string LoopCloser::gateFailure(const Alignment& a) const {
  const auto st = a.icp.status;
  if (st == odometry::IcpStatus::Lost) return "alignment lost (too few associations with the old map)";
  if (st == odometry::IcpStatus::Degenerate) return "alignment degenerate";
  if (a.scores.inlier_ratio < config_.min_inlier_ratio)
    return fmt("inlier ratio", a.scores.inlier_ratio, "<", config_.min_inlier_ratio);
  if (a.scores.rms_m > config_.max_rms_m)
    return fmt("rms residual (m)", a.scores.rms_m, ">", config_.max_rms_m);
  if (a.scores.correction_m > a.scores.drift_budget_m)
    return fmt("correction (m)", a.scores.correction_m, "> drift budget", a.scores.drift_budget_m);
  if (a.scores.correction_deg > config_.max_correction_deg)
    return fmt("correction (deg)", a.scores.correction_deg, ">", config_.max_correction_deg);
  return "";
}

std::string LoopCloser::mapCheck(const mapping::SurfelMap& map, const LoopInput& in, std::uint32_t candidate,
                                 Alignment& a, LoopOutput& out) {
  // The old map rendered at the active view's pose under the loop hypothesis, so that both views
  // share one frame: T_world_view = T_world_candidate T_candidate_scan T_scan_view.
  const Eigen::Isometry3d T_world_view = map.pose(candidate) * a.icp.T_model_data * in.T_view_scan.inverse();
  renderOld(map, T_world_view, candidate, in.active_since, out);
  cmd_.begin();
  compose_.record(cmd_, in.active_view->vertices, in.active_view->normals, old_view_.vertices,
                  old_view_.normals, composed_vertices_, composed_normals_, pixels_);
  cmd_.barrier();
  cmd_.end();
  cmd_.submitAndWait();
  double ms_new = 0.0, ms_composed = 0.0;
  const auto eq_new = icp_.linearize(*in.data_vertices, *in.data_normals, in.active_view->vertices,
                                     in.active_view->normals, in.T_view_scan, &ms_new);
  const auto eq_comp = icp_.linearize(*in.data_vertices, *in.data_normals, composed_vertices_,
                                      composed_normals_, in.T_view_scan, &ms_composed);
  out.gpu_ms += ms_new + ms_composed;
  cost_.check_ms += ms_new + ms_composed;
  if (eq_new.inliers < 1.0) return "";  // no new map to compare with (e.g. just after a lost track)
  const auto rms = [](const odometry::NormalEquations& e) {
    return std::sqrt(e.sq_error / std::max(e.inliers, 1.0));
  };
  const auto outlier_fraction = [&](const odometry::NormalEquations& e) {
    return std::max((e.matched - e.inliers) / std::max(e.matched, 1.0), config_.outlier_fraction_floor);
  };
  a.scores.residual_ratio = rms(eq_comp) / std::max(rms(eq_new), 1e-6);
  a.scores.valid_ratio = eq_comp.inliers / eq_new.inliers;
  a.scores.outlier_ratio = outlier_fraction(eq_comp) / outlier_fraction(eq_new);
  if (a.scores.residual_ratio >= config_.max_residual_ratio)
    return fmt("residual ratio", a.scores.residual_ratio, ">=", config_.max_residual_ratio);
  if (a.scores.valid_ratio < config_.min_valid_ratio)
    return fmt("valid ratio", a.scores.valid_ratio, "<", config_.min_valid_ratio);
  if (a.scores.outlier_ratio >= config_.max_outlier_ratio)
    return fmt("outlier ratio", a.scores.outlier_ratio, ">=", config_.max_outlier_ratio);
  return "";
}

namespace {

/// The detection's initial guesses, tried in this order, one per scan (decision 111): the odometry
/// offset, its rotation only, and half its translation.
constexpr Guess kGuesses[] = {Guess::Odometry, Guess::RotationOnly, Guess::HalfTranslation};

Eigen::Isometry3d guessFrom(const Eigen::Isometry3d& offset, Guess g) {
  Eigen::Isometry3d T = offset;
  if (g == Guess::RotationOnly) T.translation().setZero();
  if (g == Guess::HalfTranslation) T.translation() *= 0.5;
  return T;
}

}  // namespace

void LoopCloser::detect(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out) {
  const Eigen::Isometry3d& T_world_scan = map.pose(in.scan);
  const auto candidate =
      search_.nearest(in.scan, T_world_scan.translation(),
                      [&](std::uint32_t id) -> const Eigen::Isometry3d& { return map.pose(id); });
  if (!candidate) return;
  next_search_ = in.scan + config_.search_every_scans;
  searching_ = Searching{*candidate, 0, std::nullopt, "no alignment"};
  continueDetection(map, in, out);
}

void LoopCloser::continueDetection(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out) {
  Searching& s = *searching_;
  out.searched = true;
  const std::uint32_t c = s.candidate;
  if (s.checking) return checkHypothesis(map, in, out);
  renderOld(map, map.pose(c), c, in.active_since, out);
  // This scan's odometry offset to the candidate, as the guess asks for it: a guess left for a
  // later scan starts from that scan's own offset.
  const Guess guess = kGuesses[s.next_guess];
  Alignment a = align(in, guessFrom(map.pose(c).inverse() * map.pose(in.scan), guess), guess, out);
  setCorrection(map, c, in.scan, a);
  const std::string failure = gateFailure(a);
  const bool better =
      !s.best || (failure.empty() && !s.best_failure.empty()) ||
      (failure.empty() == s.best_failure.empty() && a.scores.inlier_ratio > s.best->scores.inlier_ratio);
  if (better) {
    s.best = a;
    s.best_failure = failure;
    s.best_scan = in.scan;
  }
  // A guess that passes is taken at once (the first usually does); otherwise the next guess waits
  // for the next scan, so that no scan pays for three alignments.
  if (!failure.empty() && ++s.next_guess < static_cast<int>(std::size(kGuesses))) return;
  if (s.best_failure.empty()) {
    s.checking = true;  // the map-based criterion on the next scan: one old-map render per scan
    return;
  }
  LoopEvent e = event(in.scan, c, "detect", *s.best);
  e.reason = s.best_failure;
  e.kind = LoopEvent::Kind::Rejected;
  events_.push_back(e);
  searching_.reset();
}

void LoopCloser::checkHypothesis(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out) {
  Searching& s = *searching_;
  const std::uint32_t c = s.candidate;
  // The alignment of scan best_scan, carried to this scan by the odometry between them (one scan).
  Alignment a = *s.best;
  a.icp.T_model_data = s.best->icp.T_model_data * (map.pose(s.best_scan).inverse() * map.pose(in.scan));
  const std::string failure = mapCheck(map, in, c, a, out);
  LoopEvent e = event(in.scan, c, "detect", a);
  e.reason = failure;
  e.kind = failure.empty() ? LoopEvent::Kind::Hypothesis : LoopEvent::Kind::Rejected;
  events_.push_back(e);
  if (failure.empty()) {
    // The loop's first edge is the alignment itself (of its own scan); verification goes on from
    // there, predicting by odometry as after any agreeing scan.
    Pending p;
    p.candidate = c;
    p.last_scan = s.best_scan;
    p.T_candidate_last = s.best->icp.T_model_data;
    p.edges.push_back(loopEdge(c, s.best_scan, s.best->icp));
    pending_ = p;
  }
  searching_.reset();
}

void LoopCloser::verify(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out) {
  Pending& p = *pending_;
  // Odometry carries the loop transform along; re-anchor on the old scan nearest to where the loop
  // puts the current scan, so that the old map's view stays centred on the sensor.
  const Eigen::Isometry3d T_c_scan =
      p.T_candidate_last * (map.pose(p.last_scan).inverse() * map.pose(in.scan));
  const Eigen::Isometry3d T_world_loop = map.pose(p.candidate) * T_c_scan;  // the scan in the old map's frame
  const std::uint32_t c =
      search_
          .nearest(in.scan, T_world_loop.translation(),
                   [&](std::uint32_t id) -> const Eigen::Isometry3d& { return map.pose(id); })
          .value_or(p.candidate);
  const Eigen::Isometry3d prediction = map.pose(c).inverse() * T_world_loop;
  renderOld(map, map.pose(c), c, in.active_since, out);
  Alignment a = align(in, prediction, Guess::Prediction, out);
  setCorrection(map, c, in.scan, a);
  std::string failure = gateFailure(a);
  const Eigen::Isometry3d disagreement = prediction.inverse() * a.icp.T_model_data;
  if (failure.empty() && disagreement.translation().norm() > config_.verify_translation_m)
    failure = fmt("disagrees with the prediction by (m)", disagreement.translation().norm(), ">",
                  config_.verify_translation_m);
  if (failure.empty() && angleDeg(disagreement) > config_.verify_rotation_deg)
    failure = fmt("disagrees with the prediction by (deg)", angleDeg(disagreement), ">",
                  config_.verify_rotation_deg);
  LoopEvent e = event(in.scan, c, "verify", a);
  if (!failure.empty()) {
    e.kind = LoopEvent::Kind::Rejected;
    e.reason = "verification failed after " + std::to_string(p.edges.size()) + " agreeing scans: " + failure;
    events_.push_back(e);
    pending_.reset();
    next_search_ = in.scan + config_.search_every_scans;
    return;
  }
  p.edges.push_back(loopEdge(c, in.scan, a.icp));
  p.candidate = c;
  p.last_scan = in.scan;
  p.T_candidate_last = a.icp.T_model_data;
  if (p.edges.size() < config_.verify_scans) return;
  e.kind = LoopEvent::Kind::Confirmed;
  e.edges = static_cast<std::uint32_t>(p.edges.size());
  events_.push_back(e);
  out.edges = std::move(p.edges);
  pending_.reset();
  next_search_ = in.scan + config_.cooldown_scans;
}

}  // namespace suma::loop
