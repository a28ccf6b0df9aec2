#pragma once
// The in-process side of the pose-graph seam: PoseGraphLink over graph::BackgroundOptimiser. Every
// loop edge asks for an optimisation on the optimiser's thread; tracking never waits for it.
// A process boundary goes here later: the same calls become pose_graph_edge_t out and
// corrected_poses_t in over LCM.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "suma/core/gnss.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/geo/gnss_factors.hpp"
#include "suma/graph/background_optimiser.hpp"
#include "suma/pipeline/pose_graph_link.hpp"

namespace suma::pipeline {

struct OptimiserLinkOptions {
  graph::OptimiseOptions optimise;
  /// ICP's J^T W J has the right shape (weak along degenerate directions) but no calibrated scale;
  /// every edge's information is scaled so that its best-determined translation direction has this
  /// standard deviation (metres). Rotations follow from the shape (about sigma / scene radius).
  double edge_sigma_m = 0.02;
  /// GNSS position factors in this graph (docs/georeferencing.md, decisions 84-88): fixes given to
  /// addFix() become position priors once the map-to-ENU frame can be estimated.
  bool gnss = false;
  /// GNSS factors from the first addFix() on (the graph process, which cannot know whether fixes will
  /// come: decision 104). Until then the link tracks the trajectory (times, poses, dead reckoning) but
  /// behaves as without GNSS (loops optimised at once, corrections as the optimiser publishes them),
  /// so a deployment without fixes is the one of before; from the first fix on as `gnss` (the
  /// updates counted from there). Ignored with `gnss`.
  bool gnss_from_first_fix = false;
  geo::OnlineGnssOptions gnss_options;
  /// With GNSS factors, the fixes enter the graph as priors only once they show that the odometry
  /// drifts (decision 110: the rigid fit of the dead-reckoned chain fails geo::gnssFactorsNeeded;
  /// latched); until then the frame is estimated at every update but the graph is as without GNSS
  /// (the rigid transform places the trajectory). From then on the odometry is trusted at the
  /// edges' own calibration (edge_sigma_m: KITTI's real drift; decision 85).
  /// Set: priors from the first estimate on, the odometry trusted at this random-walk sigma per scan
  /// and axis (no drift test). Applied by scaling the priors (information and Cauchy width), so the
  /// edges, and so the loops' weights against them, stay as without GNSS.
  std::optional<double> gnss_odometry_sigma_m;
  /// With GNSS factors, the frame is re-estimated and the priors replaced every this many scans.
  std::uint32_t gnss_every_scans = 10;
};

/// What the online GNSS factors did (the run's report).
struct OnlineGnssStats {
  std::size_t fixes = 0;                    ///< given to addFix
  std::size_t updates = 0;                  ///< successful frame estimates
  std::size_t priors = 0;                   ///< in the graph after the last update (0 before drift)
  std::size_t gated_out = 0;                ///< paired fixes the last update's gate left out
  std::size_t downweighted = 0;             ///< priors with a robust weight below 0.1 (last optimisation)
  std::optional<std::uint32_t> first_scan;  ///< the scan at which the frame was first estimated
  std::string refusal;                      ///< why the last update had no frame ("" when it had one)
  std::optional<std::uint32_t> drift_scan;  ///< the scan at which the odometry was found drifting
  std::optional<std::uint32_t> priors_from_scan;  ///< the first update that put priors in the graph
  std::string drift_reason;
  double odometry_sigma_m = 0.0;  ///< the odometry sigma of the priors (0 while there are none)
  double update_ms = 0.0;         ///< the updates' time on the tracking thread, summed (waits included)
  double wait_ms = 0.0;           ///< of which waiting for the optimisation in progress
};

class OptimiserLink : public PoseGraphLink {
 public:
  explicit OptimiserLink(const OptimiserLinkOptions& options = {});

  void addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T_world_scan) override;
  /// A GNSS fix (with options.gnss and gnss_from_first_fix off it is ignored; one out of time order,
  /// a late resend, is put in its place). It enters the graph at the next update (every
  /// gnss_every_scans odometry edges, and updateGnss()). With gnss_from_first_fix the first one
  /// switches the GNSS factors on.
  void addFix(const GnssFix& fix);
  /// The receiver's frame in the sensor frame, for the fixes (the graph process learns it from the
  /// first fix's message); replaces options.gnss_options.georef.T_sensor_gnss.
  void setGnssCalibration(const Eigen::Isometry3d& T_sensor_gnss);
  /// Whether GNSS factors are on: options.gnss, or gnss_from_first_fix once a fix came.
  bool gnssActive() const { return gnss_active_; }
  /// Waits for the optimisation in progress and holds its result for the next takeCorrections(),
  /// estimates the frame from the fixes so far and the corrected poses, replaces the priors and
  /// asks for an optimisation of this state (none while the frame cannot be estimated and no loop
  /// waits). addEdge() calls it every gnss_every_scans odometry edges; the end of a run once more.
  /// With GNSS factors, corrections (loops' too) reach the caller only through these updates, so
  /// that a run's poses do not depend on the threads' timing.
  void updateGnss();
  OnlineGnssStats gnssStats() const;
  /// The online estimate of the map-to-ENU frame (of the last update), if any.
  std::optional<geo::Georeference> gnssGeoreference() const;
  void addEdge(const PoseGraphEdge& edge) override;
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override;

  /// Blocks until the optimiser is idle (the end of a run); with GNSS factors also runs a pending
  /// loop optimisation and holds its result for the next takeCorrections().
  void waitIdle();
  /// One more optimisation over everything added (the end of a run, or a restarted graph process).
  void requestOptimisation();
  const graph::BackgroundOptimiser& optimiser() const { return optimiser_; }
  std::size_t loopEdges() const { return loop_edges_; }

  /// The information the graph gets for an edge with ICP information `icp` (see edge_sigma_m).
  static Matrix6d calibratedInformation(const Matrix6d& icp, double sigma_m);

 private:
  void setPriors(std::vector<graph::PositionPrior> priors, double sigma);

  OptimiserLinkOptions options_;
  graph::BackgroundOptimiser optimiser_;
  std::size_t loop_edges_ = 0;
  // GNSS: the trajectory as the caller holds it (corrections applied), the fixes' estimator.
  Trajectory trajectory_;
  Trajectory dead_reckoning_;  // the odometry edges composed: what the drift test judges
  bool drift_ = false;
  std::unordered_map<std::uint32_t, std::size_t> index_;
  std::unique_ptr<geo::OnlineGnssFactors> gnss_;  // set: the trajectory is tracked
  // The GNSS factors' schedule is on. Atomic: the graph process waits for the optimiser without its
  // lock while no fix came (waitIdle reads it), and a handler's first addFix may set it meanwhile.
  std::atomic<bool> gnss_active_{false};
  OnlineGnssStats gnss_stats_;
  std::uint32_t since_update_ = 0;
  bool loop_pending_ = false;  // GNSS: a loop edge waits for the next update's optimisation
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> pending_;  // GNSS: for the next takeCorrections
  void takeFromOptimiser();
};

}  // namespace suma::pipeline
