#pragma once
// The per-scan loop of SuMa (paper steps 1-5): integrate pose-graph corrections, preprocess,
// frame-to-model odometry with a frame-to-frame fallback, loop-closure detection and verification,
// map update. One instance per sequence.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/gpu/context.hpp"
#include "suma/loop/loop_closer.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/odometry/icp_solver.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/pipeline_config.hpp"
#include "suma/pipeline/pose_graph_link.hpp"
#include "suma/preprocess/preprocessor.hpp"

namespace suma::pipeline {

enum class TrackingStatus { Initialized, Tracking, Degenerate, RecoveredFrameToFrame, Lost, Skipped };
const char* toString(TrackingStatus s);

/// The GPU-timed stages of one scan (stats.csv's gpu_<stage>_ms columns, in this order).
enum class Stage : std::uint8_t { Preprocess, RenderModel, Icp, Loop, MapUpdate, Compact };
inline constexpr std::size_t kStageCount = 6;
inline constexpr std::array<Stage, kStageCount> kStages = {
    Stage::Preprocess, Stage::RenderModel, Stage::Icp, Stage::Loop, Stage::MapUpdate, Stage::Compact};
/// "preprocess", "render_model", "icp", "loop", "map_update", "compact".
const char* toString(Stage s);

/// GPU milliseconds of one scan per stage; a stage that did not run on the scan (loop closure
/// off, no compaction due, a skipped scan) has none.
class StageTimes {
 public:
  void set(Stage s, double ms) {
    ms_[index(s)] = ms;
    ran_[index(s)] = true;
  }
  bool ran(Stage s) const { return ran_[index(s)]; }
  double ms(Stage s) const { return ms_[index(s)]; }  ///< 0 when it did not run

 private:
  static std::size_t index(Stage s) { return static_cast<std::size_t>(s); }
  std::array<double, kStageCount> ms_{};
  std::array<bool, kStageCount> ran_{};
};

/// What happened to one scan: its pose and the figures of every stage.
struct ScanResult {
  std::uint32_t index = 0;
  double timestamp_s = 0.0;  ///< the pose's time: the scan's, or a deskewed sweep's middle (decision 113)
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
  /// The pose at the scan's own time (the pose above unless the sweep was deskewed: then between the
  /// previous pose and this one), for what is stamped with the scan's time (the LCM pose).
  Eigen::Isometry3d T_world_sensor_at_scan = Eigen::Isometry3d::Identity();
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
  double return_deferred_nearest_m = 0.0;  ///< with return_deferred: the nearest such pose's distance
  bool loop_searched = false;              ///< step 4 found a candidate and tried it
  std::uint32_t loop_edges = 0;            ///< verified loop edges handed to the pose graph at this scan
  // The slots each pass ran over (cost per surfel, issue 14); 0 where the pass did not run:
  std::uint32_t surfels_render_model = 0;  ///< in the blocks the model render drew (after block culling)
  std::uint32_t surfels_map_update = 0;    ///< slots in use that the update's dispatches cover
  std::uint32_t surfels_compact = 0;       ///< slots compacted (the compaction's input)
  StageTimes gpu_ms;
  /// The map update's passes (their sum is gpu_ms.ms(Stage::MapUpdate)); zero when it did not run.
  std::array<double, mapping::kUpdatePassCount> map_pass_ms{};
  double wall_ms = 0.0;
};

/// What tracking (paper step 3) produced for one scan.
struct TrackResult {
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();  ///< orthonormalised
  /// The accepted alignment in the frame of the model view (the map rendered at the last pose).
  Eigen::Isometry3d T_view_scan = Eigen::Isometry3d::Identity();
  /// J^T W J of the accepted alignment (the odometry edge's information); zero when lost.
  Matrix6d information = Matrix6d::Zero();
  TrackingStatus status = TrackingStatus::Initialized;
  std::uint32_t icp_iterations = 0;
  double inliers = 0.0, valid_pixels = 0.0, rms_residual_m = 0.0;
  double render_ms = 0.0, icp_ms = 0.0;
  std::uint32_t render_surfels = 0;  ///< ScanResult::surfels_render_model
};

/// What a map step (compaction or update, paper step 5) produced.
struct MapStepResult {
  mapping::UpdateStats stats;
  double gpu_ms = 0.0;
  std::array<double, mapping::kUpdatePassCount> pass_ms{};  ///< the update's passes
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
  /// thing on every scan; finish() once more after the last scan).
  void applyCorrections();

  /// The end of a run, after the last scan: waits until `optimiser` (the in-process pose graph
  /// behind the link; nullptr: none) is idle, moves the map by its last corrections and returns
  /// every scan's final pose (the optimised ones, as the map holds them).
  Trajectory finish(OptimiserLink* optimiser);
  /// Every scan's pose as the map holds them now, at the pose's time: the scan's, or with deskewing
  /// the middle of its sweep (decision 113).
  Trajectory trajectory() const;
  /// Every scan's own time (where a pose per scan at the scan's time is wanted: posesAtTimes()).
  const std::vector<double>& scanTimes() const { return scan_times_; }

  /// Loop-closure decisions so far (empty with loop closure off).
  const std::vector<loop::LoopEvent>& loopEvents() const;

  const mapping::SurfelMap& map() const { return map_; }
  /// The map-frame centres of the surfels created since the previous call (the viewers' map
  /// stream, decision 106): SurfelMap::createdSince over the slots appended since then (each
  /// scan's returned, then created surfels). Reads the map only: the poses cannot change.
  std::vector<Eigen::Vector3f> takeNewSurfelCentres();
  const PipelineConfig& config() const { return config_; }
  std::uint32_t scansProcessed() const { return next_; }

 private:
  std::uint32_t stream_from_scan_ = 0;  // takeNewSurfelCentres: the first scan not sent yet
  std::uint32_t stream_tail_ = 0;       // ... and the slots appended since
  void emitToGraph(const ScanResult& r, const Eigen::Isometry3d& increment, const Matrix6d& information);
  void emitLoops(const std::vector<PoseGraphEdge>& edges);
  std::optional<MapStepResult> compactIfDue();
  /// The deskew of this scan (odometry.deskew) for `motion` over the last scan interval.
  preprocess::Deskew deskewFor(const Scan& scan, const Eigen::Isometry3d& motion) const;
  preprocess::PreprocessTiming preprocess(const Scan& scan, const preprocess::Deskew& deskew);
  TrackResult track();
  /// Deskews again with the tracked motion and refines the alignment (GPU ms of the preprocessing).
  double redeskew(const Scan& scan, TrackResult& tracked);
  /// The alignment's pose and figures into `t` (not its status, iterations or information).
  void adoptAlignment(TrackResult& t, const odometry::IcpResult& res) const;
  loop::LoopOutput closeLoops(const Eigen::Isometry3d& T, const TrackResult& tracked);
  MapStepResult updateMap();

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
  preprocess::Deskew deskew_applied_;  ///< how the vertex map of the last preprocess was deskewed
  std::vector<double> timestamps_;     ///< of every pose (a deskewed sweep's middle), for trajectory()
  std::vector<double> scan_times_;     ///< of every scan
  PoseGraphLink* link_ = nullptr;
};

}  // namespace suma::pipeline
