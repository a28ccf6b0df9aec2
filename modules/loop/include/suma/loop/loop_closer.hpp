#pragma once
// Paper step 4: loop-closure detection and verification. After tracking, look for an old scan near
// the current pose (CandidateSearch), render the inactive (old) map there, align the current scan
// to it from a few initial guesses, and accept by the map-based criterion; then verify the loop over
// the following scans before its edges go to the pose graph.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/pose_graph_edge.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/loop/candidate_search.hpp"
#include "suma/loop/compose_pass.hpp"
#include "suma/loop/loop_config.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/odometry/icp_solver.hpp"

namespace suma::loop {

/// The initial guess an alignment against the old map starts from: at detection the odometry offset,
/// its rotation only, or half its translation; during verification the loop's prediction.
enum class Guess { Odometry, RotationOnly, HalfTranslation, Prediction };
/// "odometry", "rotation_only", "half_translation", "prediction" (the strings of report.json).
const char* toString(Guess g);

/// Figures of one alignment against the old map, for the report.
struct LoopScores {
  Guess guess = Guess::Odometry;  ///< the alignment's initial guess
  std::uint32_t iterations = 0;
  double inlier_ratio = 0.0;  ///< inliers / valid data pixels against the old map's view
  double rms_m = 0.0;
  double correction_m = 0.0;  ///< how far the loop moves the scan from its odometry pose
  double correction_deg = 0.0;
  double drift_budget_m = 0.0;  ///< the most the correction may be
  // Map-based criterion (composed view / new map alone); 0 when not evaluated.
  double residual_ratio = 0.0;
  double valid_ratio = 0.0;
  double outlier_ratio = 0.0;
};

/// The GPU work of one scan's loop step (detection or verification), for report.json: which part of
/// a loop scan's time goes where (issue 14).
struct LoopCost {
  std::uint32_t alignments = 0;    ///< ICP alignments against the old map's view
  std::uint32_t renders = 0;       ///< old-map views rendered
  double render_ms = 0.0;          ///< old-map views rendered
  double align_ms = 0.0;           ///< the alignments
  double check_ms = 0.0;           ///< the map-based criterion's compose and linearisations
  std::uint32_t reused_views = 0;  ///< old-map views reused instead of rendered (decision 111)
  std::uint64_t render_slots = 0;  ///< surfel slots the renders dispatched
};

/// One decision, for report.json.
struct LoopEvent {
  enum class Kind { Hypothesis, Confirmed, Rejected };
  Kind kind = Kind::Rejected;
  std::uint32_t scan = 0, candidate = 0;
  std::string stage;   ///< "detect" or "verify"
  std::string reason;  ///< why rejected; empty otherwise
  Eigen::Isometry3d T_candidate_scan = Eigen::Isometry3d::Identity();
  LoopScores scores;
  std::uint32_t edges = 0;  ///< Confirmed: loop edges handed to the pose graph
  LoopCost cost;            ///< this scan's loop work up to the decision
};
const char* toString(LoopEvent::Kind k);

/// What process() needs of the scan just tracked.
struct LoopInput {
  std::uint32_t scan = 0;
  std::uint32_t active_since = 0;              ///< surfels updated before this scan form the old map
  double step_m = 0.0;                         ///< odometry translation since the previous scan
  const gpu::Buffer* data_vertices = nullptr;  ///< sensor frame
  const gpu::Buffer* data_normals = nullptr;
  const mapping::ModelView* active_view = nullptr;  ///< the new map rendered at the previous pose
  Eigen::Isometry3d T_view_scan = Eigen::Isometry3d::Identity();  ///< scan in active_view's frame
  bool tracked = true;  ///< false: tracking lost; no loop work on this scan
};

struct LoopOutput {
  /// Confirmed on this scan (kind Loop; T_from_to maps points of scan `to` into old scan `from`,
  /// information the alignment's J^T W J): add them to the pose graph.
  std::vector<PoseGraphEdge> edges;
  double gpu_ms = 0.0;
  bool searched = false;
};

class LoopCloser {
 public:
  LoopCloser(const gpu::Context& ctx, const SensorGeometry& model_geometry, const LoopConfig& config,
             const odometry::OdometryConfig& odometry, const mapping::ModelRenderer& renderer);

  /// Step 4 for the scan whose pose map.pose(in.scan) was just set by tracking.
  LoopOutput process(const mapping::SurfelMap& map, const LoopInput& in);

  /// A scan that could not be read: it keeps its place in the travel record; a loop being
  /// verified is dropped (its next scan has no alignment to agree with).
  void skip(std::uint32_t scan, double step_m);

  const std::vector<LoopEvent>& events() const { return events_; }
  const LoopConfig& config() const { return config_; }

 private:
  struct Alignment {
    odometry::IcpResult icp;
    LoopScores scores;
  };
  /// A detection whose first guesses failed: the next one on the next scan (decision 111).
  struct Searching {
    std::uint32_t candidate = 0;
    int next_guess = 0;             ///< index into the guesses
    std::optional<Alignment> best;  ///< the best alignment so far (of an earlier scan, maybe)
    std::string best_failure;
    std::uint32_t best_scan = 0;  ///< the scan `best` aligned
    bool checking = false;        ///< best passed its gates: the map-based criterion is next
  };
  /// What the old view was last rendered for: a request with the same key draws the same surfels.
  struct OldViewKey {
    Eigen::Isometry3d T_world_view;
    std::uint32_t lo = 0, hi = 0;
    std::uint64_t pose_revision = 0;  ///< SurfelMap::poseRevision
  };
  struct Pending {
    std::uint32_t candidate = 0;
    std::uint32_t last_scan = 0;
    Eigen::Isometry3d T_candidate_last = Eigen::Isometry3d::Identity();
    std::vector<PoseGraphEdge> edges;
  };

  void detect(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out);
  /// The next guess of the detection in progress (searching_), and its decision after the last.
  void continueDetection(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out);
  /// The map-based criterion for the alignment that passed its gates on the previous scan, and the
  /// detection's decision.
  void checkHypothesis(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out);
  void verify(const mapping::SurfelMap& map, const LoopInput& in, LoopOutput& out);
  /// The old (inactive) map at T_world_view, as it was around scan `candidate`: the surfels alive
  /// within old_view_window_scans of it (docs/decisions.md 96).
  void renderOld(const mapping::SurfelMap& map, const Eigen::Isometry3d& T_world_view,
                 std::uint32_t candidate, std::uint32_t active_since, LoopOutput& out);
  Alignment align(const LoopInput& in, const Eigen::Isometry3d& T_guess, Guess guess, LoopOutput& out);
  /// The event of a decision on `scan` from alignment `a` (its transform, scores and this scan's
  /// cost so far); the caller sets kind and reason.
  LoopEvent event(std::uint32_t scan, std::uint32_t candidate, const char* stage, const Alignment& a) const;
  /// Why an alignment fails the per-alignment gates ("" when it passes).
  std::string gateFailure(const Alignment& a) const;
  /// Fills the map-based ratios; why they fail ("" when they pass).
  std::string mapCheck(const mapping::SurfelMap& map, const LoopInput& in, std::uint32_t candidate,
                       Alignment& a, LoopOutput& out);
  void setCorrection(const mapping::SurfelMap& map, std::uint32_t candidate, std::uint32_t scan,
                     Alignment& a) const;

  LoopConfig config_;
  std::uint32_t pixels_;
  const mapping::ModelRenderer& renderer_;
  CandidateSearch search_;
  ComposePass compose_;
  odometry::IcpSolver icp_;
  mapping::ModelView old_view_;
  gpu::Buffer composed_vertices_, composed_normals_;
  gpu::CommandBuffer cmd_;
  gpu::GpuTimer timer_;
  std::optional<Pending> pending_;
  std::optional<Searching> searching_;
  std::optional<OldViewKey> old_view_key_;
  LoopCost cost_;  ///< the current scan's, so far
  std::uint32_t next_search_ = 0;
  std::vector<LoopEvent> events_;
};

}  // namespace suma::loop
