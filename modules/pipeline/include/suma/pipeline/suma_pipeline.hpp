#pragma once
// The per-scan loop of SuMa (paper steps 1-5): integrate pose-graph corrections, preprocess,
// frame-to-model odometry with a frame-to-frame fallback, loop-closure detection and verification,
// map update. One instance per sequence.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/gpu/context.hpp"
#include "suma/loop/loop_closer.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/odometry/icp_solver.hpp"
#include "suma/pipeline/pipeline_config.hpp"
#include "suma/pipeline/pose_graph_link.hpp"
#include "suma/preprocess/preprocessor.hpp"

namespace suma::pipeline {

enum class TrackingStatus { Initialized, Tracking, Degenerate, RecoveredFrameToFrame, Lost, Skipped };
const char* toString(TrackingStatus s);

/// What happened to one scan: its pose and the figures of every stage.
struct ScanResult {
  std::uint32_t index = 0;
  double timestamp_s = 0.0;
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
  TrackingStatus status = TrackingStatus::Initialized;
  std::uint32_t icp_iterations = 0;
  double inliers = 0.0;
  double valid_pixels = 0.0;
  double rms_residual_m = 0.0;
  std::uint32_t surfels = 0;  ///< slots in use after the update
  std::uint32_t surfels_created = 0;
  std::uint32_t surfels_dropped = 0;    ///< did not fit the capacity
  std::uint32_t evict_before = 0;       ///< > 0: capacity pressure evicts surfels not updated since this scan
  std::uint64_t surfels_host = 0;       ///< surfels held in host memory (outside the active area)
  std::uint32_t surfels_offloaded = 0;  ///< moved to host memory by this scan's compaction
  std::uint32_t surfels_returned = 0;   ///< brought back to the GPU by this scan's compaction
  std::uint32_t return_deferred = 0;    ///< back in the area but kept on the host (capacity)
  bool loop_searched = false;           ///< step 4 found a candidate and tried it
  std::uint32_t loop_edges = 0;         ///< verified loop edges handed to the pose graph at this scan
  /// GPU milliseconds per stage ("preprocess", "render_model", "icp", "loop", "map_update", "compact").
  std::vector<std::pair<std::string, double>> gpu_ms;
  double wall_ms = 0.0;
};

class SumaPipeline {
 public:
  SumaPipeline(const gpu::Context& ctx, const PipelineConfig& config);

  /// Connects a pose-graph optimiser (not owned; nullptr disconnects). From then on every scan's
  /// pose and odometry edge go to it, and its corrections move the map at the next scan (step 1).
  void setPoseGraphLink(PoseGraphLink* link) { link_ = link; }

  /// Processes the next scan of the sequence.
  ScanResult process(const Scan& scan);
  /// Accounts for a scan that could not be read: its pose is the constant-velocity prediction and
  /// the map is not updated (status Skipped), so every input scan keeps its line in the outputs.
  ScanResult skip(double timestamp_s);

  /// Moves the map by the corrections the pose graph has published (process() does this first
  /// thing on every scan; call it once more after the last scan, when the optimiser is idle).
  void applyCorrections();

  /// Loop-closure decisions so far (empty with loop closure off).
  const std::vector<loop::LoopEvent>& loopEvents() const;

  const mapping::SurfelMap& map() const { return map_; }
  const PipelineConfig& config() const { return config_; }
  std::uint32_t scansProcessed() const { return next_; }

 private:
  void emitToGraph(const ScanResult& r, const Eigen::Isometry3d& increment, const Matrix6d& information);
  void runCompactionIfDue(ScanResult& r);
  Eigen::Isometry3d track(ScanResult& r);
  void updateMap(ScanResult& r);
  std::vector<PoseGraphEdge> closeLoops(ScanResult& r, const Eigen::Isometry3d& T);

  PipelineConfig config_;
  preprocess::Preprocessor preprocessor_;
  mapping::SurfelMap map_;
  mapping::MapUpdater updater_;
  mapping::ModelView model_;
  mapping::ModelView update_view_;
  odometry::IcpSolver icp_;
  std::unique_ptr<loop::LoopCloser> loops_;   ///< null with loop closure off
  gpu::Buffer prev_vertices_, prev_normals_;  ///< last scan's data maps, for the frame-to-frame fallback
  gpu::CommandBuffer cmd_;
  gpu::GpuTimer timer_;
  std::uint32_t next_ = 0;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_increment_ = Eigen::Isometry3d::Identity();
  Matrix6d last_information_ = Matrix6d::Zero();
  Eigen::Isometry3d last_T_view_scan_ = Eigen::Isometry3d::Identity();  ///< tracking result in model_'s frame
  PoseGraphLink* link_ = nullptr;
};

}  // namespace suma::pipeline
