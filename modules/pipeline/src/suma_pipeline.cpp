#include "suma/pipeline/suma_pipeline.hpp"

#include <chrono>
#include <cmath>

#include "suma/gpu/timer.hpp"

namespace suma::pipeline {

using odometry::IcpStatus;

const char* toString(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::Initialized:
      return "initialized";
    case TrackingStatus::Tracking:
      return "tracking";
    case TrackingStatus::Degenerate:
      return "degenerate";
    case TrackingStatus::RecoveredFrameToFrame:
      return "frame_to_frame";
    case TrackingStatus::Lost:
      return "lost";
    case TrackingStatus::Skipped:
      return "skipped";
  }
  return "?";
}

const char* toString(Stage s) {
  switch (s) {
    case Stage::Preprocess:
      return "preprocess";
    case Stage::RenderModel:
      return "render_model";
    case Stage::Icp:
      return "icp";
    case Stage::Loop:
      return "loop";
    case Stage::MapUpdate:
      return "map_update";
    case Stage::Compact:
      return "compact";
  }
  return "?";
}

namespace {

std::size_t pixels(const SensorGeometry& g) { return static_cast<std::size_t>(g.width) * g.height; }

bool jumped(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& result,
            const odometry::OdometryConfig& c) {
  const Eigen::Isometry3d d = predicted.inverse() * result;
  return d.translation().norm() > c.fallback_translation_m ||
         Eigen::AngleAxisd(d.linear()).angle() > c.fallback_rotation_rad;
}

/// Two estimates of one motion agree: within a quarter of the jump thresholds.
bool agree(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const odometry::OdometryConfig& c) {
  const Eigen::Isometry3d d = a.inverse() * b;
  return d.translation().norm() <= 0.25 * c.fallback_translation_m &&
         Eigen::AngleAxisd(d.linear()).angle() <= 0.25 * c.fallback_rotation_rad;
}

}  // namespace

SumaPipeline::SumaPipeline(const gpu::Context& ctx, const PipelineConfig& config)
    : config_(config),
      preprocessor_(ctx, config.sensor),
      map_(ctx, config.map),
      updater_(ctx, config.sensor, config.map),
      model_(ctx, mapping::modelGeometry(config.sensor, config.map.model_max_range_m), "model view"),
      update_view_(ctx, mapping::modelGeometry(config.sensor, config.map.model_max_range_m), "update view"),
      icp_(ctx, mapping::modelGeometry(config.sensor, config.map.model_max_range_m), config.odometry),
      prev_vertices_(ctx, pixels(config.sensor) * 16, gpu::MemoryUsage::DeviceLocal, "previous vertices"),
      prev_normals_(ctx, pixels(config.sensor) * 16, gpu::MemoryUsage::DeviceLocal, "previous normals"),
      cmd_(ctx),
      timer_(ctx, 16) {
  if (config.loops.enabled) {
    loops_ = std::make_unique<loop::LoopCloser>(
        ctx, mapping::modelGeometry(config.sensor, config.map.model_max_range_m), config.loops,
        config.odometry, updater_.renderer());
  }
}

const std::vector<loop::LoopEvent>& SumaPipeline::loopEvents() const {
  static const std::vector<loop::LoopEvent> none;
  return loops_ ? loops_->events() : none;
}

ScanResult SumaPipeline::process(const Scan& scan) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanResult r;
  r.index = next_;
  r.timestamp_s = scan.timestamp_s;
  timestamps_.push_back(scan.timestamp_s);
  scan_times_.push_back(scan.timestamp_s);
  applyCorrections();  // step 1
  if (const std::optional<MapStepResult> c = compactIfDue()) {
    r.gpu_ms.set(Stage::Compact, c->gpu_ms);
    r.surfels_offloaded = c->stats.offloaded;
    r.surfels_returned = c->stats.returned;
    r.return_deferred = c->stats.return_deferred;
    r.return_deferred_nearest_m = c->stats.return_deferred_nearest_m;
    r.surfels_compact = c->stats.compacted_slots;
  }

  // Step 2, deskewed by the predicted motion (the last one: constant velocity) where it applies.
  const preprocess::Deskew predicted_deskew =
      next_ >= 2 ? deskewFor(scan, last_increment_) : preprocess::Deskew{};
  double pre_ms = 0.0;
  for (const auto& [name, ms] : preprocess(scan, predicted_deskew).gpu_ms) pre_ms += ms;

  TrackResult tracked = next_ == 0 ? TrackResult{} : track();  // step 3
  if (tracked.status == TrackingStatus::Lost && predicted_deskew.mode != preprocess::Deskew::Mode::Off) {
    // A sweep deskewed by a wrong prediction (a sharp turn begins) can fail where the sweep as
    // measured does not: align that, then deskew by what it found.
    for (const auto& [name, ms] : preprocess(scan, preprocess::Deskew{}).gpu_ms) pre_ms += ms;
    const double first_ms = tracked.render_ms + tracked.icp_ms;
    tracked = track();
    tracked.icp_ms += first_ms;
  }
  if (next_ > 0) pre_ms += redeskew(scan, tracked);
  // A deskewed sweep is in the frame of its middle: so is its pose, and the time it is at.
  r.T_world_sensor_at_scan = tracked.T_world_sensor;
  if (deskew_applied_.mode != preprocess::Deskew::Mode::Off) {
    r.timestamp_s += 0.5 * deskew_applied_.interval_s;
    timestamps_.back() = r.timestamp_s;
    r.T_world_sensor_at_scan = interpolatePose({timestamps_[next_ - 1], last_pose_},
                                               {r.timestamp_s, tracked.T_world_sensor}, scan.timestamp_s);
  }
  r.gpu_ms.set(Stage::Preprocess, pre_ms);
  const Eigen::Isometry3d& T = tracked.T_world_sensor;
  r.T_world_sensor = T;
  r.status = tracked.status;
  if (next_ > 0) {
    r.gpu_ms.set(Stage::RenderModel, tracked.render_ms);
    r.gpu_ms.set(Stage::Icp, tracked.icp_ms);
    r.surfels_render_model = tracked.render_surfels;
  }
  r.icp_iterations = tracked.icp_iterations;
  r.inliers = tracked.inliers;
  r.valid_pixels = tracked.valid_pixels;
  r.rms_residual_m = tracked.rms_residual_m;
  map_.setPose(next_, T);

  loop::LoopOutput loops;  // step 4
  if (loops_) {
    loops = closeLoops(T, tracked);
    r.loop_searched = loops.searched;
    r.loop_edges = static_cast<std::uint32_t>(loops.edges.size());
    r.gpu_ms.set(Stage::Loop, loops.gpu_ms);
  }

  const MapStepResult update = updateMap();  // step 5
  r.gpu_ms.set(Stage::MapUpdate, update.gpu_ms);
  r.map_pass_ms = update.pass_ms;
  r.surfels = update.stats.surfels_after;
  r.surfels_created = update.stats.created;
  r.surfels_dropped = update.stats.dropped_at_capacity;
  r.evict_before = update.stats.evict_before;
  r.surfels_host = update.stats.host_surfels;
  r.surfels_map_update = update.stats.surfels_before;
  stream_tail_ += r.surfels_created + r.surfels_returned;

  const Eigen::Isometry3d increment =
      next_ > 0 ? orthonormalised(last_pose_.inverse() * T) : Eigen::Isometry3d::Identity();
  emitToGraph(r, increment, tracked.information);
  emitLoops(loops.edges);  // after this scan's pose and odometry edge
  if (next_ > 0) last_increment_ = increment;
  last_pose_ = T;
  ++next_;
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<Eigen::Vector3f> SumaPipeline::takeNewSurfelCentres() {
  std::vector<Eigen::Vector3f> gained = map_.createdSince(stream_from_scan_, stream_tail_);
  stream_from_scan_ = map_.numPoses();
  stream_tail_ = 0;
  return gained;
}

ScanResult SumaPipeline::skip(double timestamp_s) {
  ScanResult r;
  r.index = next_;
  r.timestamp_s = timestamp_s;
  r.status = TrackingStatus::Skipped;
  timestamps_.push_back(timestamp_s);
  scan_times_.push_back(timestamp_s);
  r.T_world_sensor = next_ == 0 ? Eigen::Isometry3d::Identity() : last_pose_ * last_increment_;
  r.T_world_sensor_at_scan = r.T_world_sensor;
  r.surfels = map_.size();
  map_.setPose(next_, r.T_world_sensor);
  if (loops_) loops_->skip(next_, next_ > 0 ? last_increment_.translation().norm() : 0.0);
  emitToGraph(r, next_ > 0 ? last_increment_ : Eigen::Isometry3d::Identity(), Matrix6d::Zero());
  last_pose_ = r.T_world_sensor;
  ++next_;
  return r;
}

void SumaPipeline::applyCorrections() {
  if (!link_) return;
  for (const auto& [id, T] : link_->takeCorrections()) {
    if (id >= next_) continue;                        // the optimiser cannot know scans it has not seen
    map_.setPose(id, orthonormalised(T));             // surfels of scan id follow (stored in its frame)
    if (id + 1 == next_) last_pose_ = map_.pose(id);  // tracking continues from the corrected pose
  }
}

void SumaPipeline::emitToGraph(const ScanResult& r, const Eigen::Isometry3d& increment,
                               const Matrix6d& information) {
  if (!link_) return;
  link_->addPose(r.index, r.timestamp_s, r.T_world_sensor);
  if (r.index == 0) return;
  PoseGraphEdge e;
  e.from = r.index - 1;
  e.to = r.index;
  e.T_from_to = increment;
  e.information = information;
  link_->addEdge(e);
}

void SumaPipeline::emitLoops(const std::vector<PoseGraphEdge>& edges) {
  if (!link_) return;
  for (PoseGraphEdge e : edges) {
    e.T_from_to = orthonormalised(e.T_from_to);
    link_->addEdge(e);
  }
}

Trajectory SumaPipeline::trajectory() const {
  Trajectory t;
  t.reserve(timestamps_.size());
  for (std::uint32_t i = 0; i < timestamps_.size(); ++i) t.push_back({timestamps_[i], map_.pose(i)});
  return t;
}

Trajectory SumaPipeline::finish(OptimiserLink* optimiser) {
  if (optimiser) optimiser->waitIdle();
  applyCorrections();
  return trajectory();
}

loop::LoopOutput SumaPipeline::closeLoops(const Eigen::Isometry3d& T, const TrackResult& tracked) {
  loop::LoopInput in;
  in.scan = next_;
  in.active_since = updater_.activeSince(next_);
  in.step_m = (last_pose_.inverse() * T).translation().norm();
  in.data_vertices = &preprocessor_.vertexMap();
  in.data_normals = &preprocessor_.normalMap();
  in.active_view = &model_;
  in.T_view_scan = tracked.T_view_scan;
  in.tracked = tracked.status != TrackingStatus::Lost;
  return loops_->process(map_, in);
}

std::optional<MapStepResult> SumaPipeline::compactIfDue() {
  if (!updater_.compactionDue(map_, next_)) return std::nullopt;  // no submission on the other scans
  MapStepResult c;
  c.gpu_ms = gpu::submitTimed(cmd_, timer_, toString(Stage::Compact),
                              [&] { updater_.recordCompactionIfDue(cmd_, map_, next_); });
  c.stats = updater_.finish(map_);
  if (!c.stats.compacted) return std::nullopt;
  return c;
}

preprocess::Deskew SumaPipeline::deskewFor(const Scan& scan, const Eigen::Isometry3d& motion) const {
  using Mode = odometry::OdometryConfig::Deskew;
  preprocess::Deskew deskew;
  const bool has_times = !scan.time_offset_s.empty() && scan.time_offset_s.size() == scan.points.size();
  const Mode mode = config_.odometry.deskew;
  if (mode == Mode::Off || (mode == Mode::Auto && !has_times) || next_ < 1) return deskew;
  const Eigen::AngleAxisd aa(motion.linear());
  deskew.mode = has_times ? preprocess::Deskew::Mode::Times : preprocess::Deskew::Mode::Azimuth;
  deskew.translation_m = motion.translation();
  deskew.rotation_rad = aa.axis() * aa.angle();
  // The motion spans the last scan interval; 0.1 s where the times do not say (equal times).
  const double dt = scan_times_[next_] - scan_times_[next_ - 1];
  deskew.interval_s = dt > 1e-4 ? dt : 0.1;
  return deskew;
}

preprocess::PreprocessTiming SumaPipeline::preprocess(const Scan& scan, const preprocess::Deskew& deskew) {
  preprocess::PreprocessTiming timing;
  preprocessor_.run(scan, &timing, deskew);
  deskew_applied_ = deskew;
  return timing;
}

TrackResult SumaPipeline::track() {
  TrackResult t;
  // Model view of the active map at the last pose (paper step 3).
  mapping::RenderRequest req;
  req.T_world_view = last_pose_;
  req.active_since = updater_.activeSince(next_ - 1);
  if (config_.map.track_stable_only && next_ > config_.map.bootstrap_scans) {
    req.min_stability = static_cast<float>(config_.map.stability_stable);
  }
  t.render_ms = gpu::submitTimed(cmd_, timer_, toString(Stage::RenderModel),
                                 [&] { updater_.renderer().record(cmd_, map_, req, model_); });
  t.render_surfels = model_.blockList().slots(map_.size());  // the slots the render dispatched

  const Eigen::Isometry3d predicted = last_increment_;  // constant velocity
  odometry::IcpResult res = icp_.solve(preprocessor_.vertexMap(), preprocessor_.normalMap(), model_.vertices,
                                       model_.normals, predicted);
  t.icp_ms = res.gpu_ms;
  t.status = res.status == IcpStatus::Degenerate ? TrackingStatus::Degenerate : TrackingStatus::Tracking;
  // The jump test needs a velocity: the second scan has none (its prediction is "no motion").
  const bool check_jump = next_ >= 2;
  const bool jump = check_jump && jumped(predicted, res.T_model_data, config_.odometry);
  // A weak alignment (few of the data pixels agree with the model: a sparse scene, a map that the
  // last scans' failures left thin) is checked like a jump (decision 119).
  const bool weak = res.status != IcpStatus::Lost && res.valid > 0.0 &&
                    res.inliers < config_.odometry.weak_inlier_ratio * res.valid;
  if (res.status == IcpStatus::Lost || jump || weak) {
    // Fall back to frame-to-frame against the previous scan. When both alignments agree, the
    // prediction was wrong (a sharp turn begins). A car cannot change its motion by more than the
    // jump thresholds within one scan otherwise, so when frame-to-frame jumps too, keep the prediction.
    odometry::IcpResult f2f = icp_.solve(preprocessor_.vertexMap(), preprocessor_.normalMap(), prev_vertices_,
                                         prev_normals_, predicted);
    t.icp_ms += f2f.gpu_ms;
    const bool f2f_ok = f2f.status != IcpStatus::Lost;
    const bool f2f_steady = !(check_jump && jumped(predicted, f2f.T_model_data, config_.odometry));
    // Both alignments agree on a motion the prediction did not foresee (a sharp turn begins): the
    // prediction was wrong, not the map. Or weak, but frame-to-frame is no better supported.
    // Either way the frame-to-model result stays.
    const bool agreed = res.status != IcpStatus::Lost && f2f_ok &&
                        agree(res.T_model_data, f2f.T_model_data, config_.odometry);
    const bool weak_but_best =
        weak && !jump && !(f2f_ok && f2f_steady && f2f.inlierRatio() > res.inlierRatio());
    if (!agreed && !weak_but_best) {
      if (f2f_ok && f2f_steady) {
        res = f2f;
        t.status = TrackingStatus::RecoveredFrameToFrame;
      } else {
        res.T_model_data = predicted;
        t.status = TrackingStatus::Lost;
      }
    }
  }
  t.icp_iterations = res.iterations;
  t.information = t.status == TrackingStatus::Lost ? Matrix6d::Zero() : res.information;
  adoptAlignment(t, res);
  return t;
}

void SumaPipeline::adoptAlignment(TrackResult& t, const odometry::IcpResult& res) const {
  t.inliers = res.inliers;
  t.valid_pixels = res.valid;
  t.rms_residual_m = res.rms_residual_m;
  t.T_view_scan = res.T_model_data;
  t.T_world_sensor = orthonormalised(last_pose_ * res.T_model_data);
}

double SumaPipeline::redeskew(const Scan& scan, TrackResult& tracked) {
  // The motion just tracked is a better guess of this sweep's than the one predicted before it (a
  // turn begins): deskew again with it and align once more from the tracked pose, so that the pose
  // and the map update see the same points (decision 113). The second scan had no motion to deskew
  // with before; this is where it gets one.
  if (tracked.status == TrackingStatus::Lost) return 0.0;
  const preprocess::Deskew d =
      deskewFor(scan, orthonormalised(last_pose_.inverse() * tracked.T_world_sensor));
  if (d.mode == preprocess::Deskew::Mode::Off) return 0.0;
  double ms = 0.0;
  for (const auto& [name, pass_ms] : preprocess(scan, d).gpu_ms) ms += pass_ms;
  const odometry::IcpResult res = icp_.solve(preprocessor_.vertexMap(), preprocessor_.normalMap(),
                                             model_.vertices, model_.normals, tracked.T_view_scan);
  tracked.icp_ms += res.gpu_ms;
  if (res.status == odometry::IcpStatus::Lost ||
      jumped(tracked.T_view_scan, res.T_model_data, config_.odometry))
    return ms;  // keep the first alignment
  tracked.icp_iterations += res.iterations;
  tracked.information = res.information;
  adoptAlignment(tracked, res);
  return ms;
}

MapStepResult SumaPipeline::updateMap() {
  MapStepResult u;
  const auto passes = gpu::submitTimed(cmd_, timer_, [&] {
    updater_.recordUpdate(cmd_, map_, next_, preprocessor_.vertexMap(), preprocessor_.normalMap(),
                          update_view_, &timer_);
    cmd_.copy(preprocessor_.vertexMap(), prev_vertices_, prev_vertices_.size());
    cmd_.copy(preprocessor_.normalMap(), prev_normals_, prev_normals_.size());
    cmd_.barrier();
  });
  for (const auto& [name, ms] : passes) {
    for (std::size_t k = 0; k < mapping::kUpdatePassCount; ++k) {
      if (name == mapping::toString(static_cast<mapping::UpdatePass>(k))) u.pass_ms[k] = ms;
    }
    u.gpu_ms += ms;
  }
  u.stats = updater_.finish(map_);
  return u;
}

}  // namespace suma::pipeline
