#include "suma/pipeline/suma_pipeline.hpp"

#include <chrono>
#include <cmath>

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
  applyCorrections();  // step 1
  runCompactionIfDue(r);

  preprocess::PreprocessTiming pt;
  preprocess::Deskew deskew;
  if (config_.odometry.deskew && next_ >= 2) {  // needs a velocity
    const Eigen::AngleAxisd aa(last_increment_.linear());
    deskew.enabled = true;
    deskew.translation_m = last_increment_.translation();
    deskew.rotation_rad = aa.axis() * aa.angle();
  }
  preprocessor_.run(scan, &pt, deskew);
  double pre_ms = 0.0;
  for (const auto& [name, ms] : pt.gpu_ms) pre_ms += ms;
  r.gpu_ms.emplace_back("preprocess", pre_ms);

  const Eigen::Isometry3d T = next_ == 0 ? Eigen::Isometry3d::Identity() : orthonormalised(track(r));
  r.T_world_sensor = T;
  map_.setPose(next_, T);
  const std::vector<PoseGraphEdge> loop_edges = closeLoops(r, T);  // step 4
  updateMap(r);

  const Eigen::Isometry3d increment =
      next_ > 0 ? orthonormalised(last_pose_.inverse() * T) : Eigen::Isometry3d::Identity();
  emitToGraph(r, increment, last_information_);
  if (link_) {
    for (PoseGraphEdge e : loop_edges) {
      e.T_from_to = orthonormalised(e.T_from_to);
      link_->addEdge(e);
    }
  }
  if (next_ > 0) last_increment_ = increment;
  last_pose_ = T;
  ++next_;
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ScanResult SumaPipeline::skip(double timestamp_s) {
  ScanResult r;
  r.index = next_;
  r.timestamp_s = timestamp_s;
  r.status = TrackingStatus::Skipped;
  r.T_world_sensor = next_ == 0 ? Eigen::Isometry3d::Identity() : last_pose_ * last_increment_;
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

std::vector<PoseGraphEdge> SumaPipeline::closeLoops(ScanResult& r, const Eigen::Isometry3d& T) {
  if (!loops_) return {};
  loop::LoopInput in;
  in.scan = next_;
  in.active_since = updater_.activeSince(next_);
  in.step_m = (last_pose_.inverse() * T).translation().norm();
  in.data_vertices = &preprocessor_.vertexMap();
  in.data_normals = &preprocessor_.normalMap();
  in.active_view = &model_;
  in.T_view_scan = last_T_view_scan_;
  in.tracked = r.status != TrackingStatus::Lost;
  loop::LoopOutput out = loops_->process(map_, in);
  r.loop_searched = out.searched;
  r.loop_edges = static_cast<std::uint32_t>(out.edges.size());
  r.gpu_ms.emplace_back("loop", out.gpu_ms);
  return std::move(out.edges);
}

void SumaPipeline::runCompactionIfDue(ScanResult& r) {
  if (!updater_.compactionDue(map_, next_)) return;  // no submission on the other scans
  cmd_.begin();
  timer_.reset(cmd_);
  timer_.begin(cmd_, "compact");
  updater_.recordCompactionIfDue(cmd_, map_, next_);
  timer_.end(cmd_);
  cmd_.end();
  cmd_.submitAndWait();
  const mapping::UpdateStats s = updater_.finish(map_);
  if (s.compacted) r.gpu_ms.emplace_back("compact", timer_.read().front().second);
  r.surfels_offloaded = s.offloaded;
  r.surfels_returned = s.returned;
  r.return_deferred = s.return_deferred;
}

Eigen::Isometry3d SumaPipeline::track(ScanResult& r) {
  // Model view of the active map at the last pose (paper step 3).
  mapping::RenderRequest req;
  req.T_world_view = last_pose_;
  req.active_since = updater_.activeSince(next_ - 1);
  if (config_.map.track_stable_only && next_ > config_.map.bootstrap_scans) {
    req.min_stability = static_cast<float>(config_.map.stability_stable);
  }
  cmd_.begin();
  timer_.reset(cmd_);
  timer_.begin(cmd_, "render_model");
  updater_.renderer().record(cmd_, map_, req, model_);
  cmd_.barrier();
  timer_.end(cmd_);
  cmd_.end();
  cmd_.submitAndWait();
  r.gpu_ms.emplace_back("render_model", timer_.read().front().second);

  const Eigen::Isometry3d predicted = last_increment_;  // constant velocity
  odometry::IcpResult res = icp_.solve(preprocessor_.vertexMap(), preprocessor_.normalMap(), model_.vertices,
                                       model_.normals, predicted);
  double icp_ms = res.gpu_ms;
  r.status = res.status == IcpStatus::Degenerate ? TrackingStatus::Degenerate : TrackingStatus::Tracking;
  // The jump test needs a velocity: the second scan has none (its prediction is "no motion").
  const bool check_jump = next_ >= 2;
  if (res.status == IcpStatus::Lost ||
      (check_jump && jumped(predicted, res.T_model_data, config_.odometry))) {
    // Fall back to frame-to-frame against the previous scan. When both alignments agree, the
    // prediction was wrong (a sharp turn begins). A car cannot change its motion by more than the
    // jump thresholds within one scan otherwise, so when frame-to-frame jumps too, keep the prediction.
    odometry::IcpResult f2f = icp_.solve(preprocessor_.vertexMap(), preprocessor_.normalMap(), prev_vertices_,
                                         prev_normals_, predicted);
    icp_ms += f2f.gpu_ms;
    const bool f2f_ok = f2f.status != IcpStatus::Lost;
    if (res.status != IcpStatus::Lost && f2f_ok &&
        agree(res.T_model_data, f2f.T_model_data, config_.odometry)) {
      // Both alignments agree on a motion the prediction did not foresee (a sharp turn begins):
      // the prediction was wrong, not the map. Keep the frame-to-model result.
    } else if (f2f_ok && !(check_jump && jumped(predicted, f2f.T_model_data, config_.odometry))) {
      res = f2f;
      r.status = TrackingStatus::RecoveredFrameToFrame;
    } else {
      res.T_model_data = predicted;
      r.status = TrackingStatus::Lost;
    }
  }
  r.gpu_ms.emplace_back("icp", icp_ms);
  r.icp_iterations = res.iterations;
  last_information_ = r.status == TrackingStatus::Lost ? Matrix6d::Zero() : res.information;
  r.inliers = res.inliers;
  r.valid_pixels = res.valid;
  r.rms_residual_m = res.rms_residual_m;
  last_T_view_scan_ = res.T_model_data;
  return last_pose_ * res.T_model_data;
}

void SumaPipeline::updateMap(ScanResult& r) {
  cmd_.begin();
  timer_.reset(cmd_);
  updater_.recordUpdate(cmd_, map_, next_, preprocessor_.vertexMap(), preprocessor_.normalMap(), update_view_,
                        &timer_);
  cmd_.copy(preprocessor_.vertexMap(), prev_vertices_, prev_vertices_.size());
  cmd_.copy(preprocessor_.normalMap(), prev_normals_, prev_normals_.size());
  cmd_.barrier();
  cmd_.end();
  cmd_.submitAndWait();
  double total = 0.0;
  for (const auto& [name, ms] : timer_.read()) {
    r.gpu_ms.emplace_back("map_" + name, ms);
    total += ms;
  }
  r.gpu_ms.emplace_back("map_update", total);
  const mapping::UpdateStats s = updater_.finish(map_);
  r.surfels = s.surfels_after;
  r.surfels_created = s.created;
  r.surfels_dropped = s.dropped_at_capacity;
  r.evict_before = s.evict_before;
  r.surfels_host = s.host_surfels;
}

}  // namespace suma::pipeline
