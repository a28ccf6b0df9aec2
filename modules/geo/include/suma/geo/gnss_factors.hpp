#pragma once
// GNSS position factors in the pose graph: the trajectory bent onto the fixes (not only rotated onto
// them), for drives whose odometry drifts. The georeference's inlier fixes become unary factors
// (graph::PositionPrior: the antenna point of the scan nearest in time, with the fix's covariance,
// Cauchy kernel) beside odometry edges between consecutive scans; CHOLMOD solves it.
#include <optional>
#include <string>
#include <vector>

#include "suma/core/trajectory.hpp"
#include "suma/geo/georef.hpp"
#include "suma/graph/pose_graph.hpp"

namespace suma::geo {

struct GnssFactorOptions {
  /// Odometry edge sigmas (per axis): a floor plus a share of the step (KITTI-grade LiDAR odometry
  /// drifts about 1 % and 0.014 deg/m; the share is that, the floor the ICP's precision).
  double sigma_t_m = 0.01, sigma_t_per_m = 0.01;
  double sigma_r_rad = 0.0005, sigma_r_per_m = 0.00025;
  double prior_cauchy_c = 3.0;  ///< sqrt(chi2) of a fix at which its weight halves
  double min_sigma_m = 0.05;    ///< a fix's sigma at least this (per axis)
  int max_iterations = 50;
  /// Bend, re-fit the rigid georeference on the bent trajectory (fixes that a drifting trajectory
  /// made outliers become inliers), bend again from the original with them: until the inliers stay.
  int max_rounds = 6;
};

struct GnssFactorResult {
  Trajectory poses;                            ///< the bent trajectory (map frame)
  std::vector<Eigen::Isometry3d> corrections;  ///< per scan: new pose * old pose^-1 (map frame)
  std::size_t factors = 0;                     ///< fixes in the graph (the georeference's inliers)
  std::size_t downweighted = 0;                ///< factors left with a robust weight below 0.1
  double max_correction_m = 0.0;               ///< the largest move of a scan position
  std::string stop;                            ///< why the optimiser stopped (last round)
  int rounds = 0;
  Georeference georeference;  ///< the rigid georeference of the bent trajectory
};

/// The unary factors of the fixes `g` paired with `poses` (one per g.residuals[k] with use[k], on
/// the scan nearest in time: the antenna point at the fix's time, with the fix's covariance, in the
/// map frame through g.T_enu_map); a fix that cannot be interpolated is left out. `use` empty: every
/// paired fix.
std::vector<graph::PositionPrior> gnssPositionPriors(const Trajectory& poses, const Georeference& g,
                                                     const GeorefOptions& options,
                                                     const GnssFactorOptions& fo,
                                                     const std::vector<char>& use);

/// The online gate (the fix-quality gates are estimateGeoreference's): per g.residuals[k], whether
/// its residual agrees with the median residual of the fixes within +-window_s of it, within
/// max(inlier_threshold_m, inlier_sigmas * sigma) horizontally and twice that vertically (sigma the
/// fix's accuracy, else g's horizontal residual per axis). Drift moves the residuals of neighbouring
/// fixes together and stays in; a multipath jump moves one fix and goes. With fewer than
/// `min_neighbours` neighbours the rigid fit's own inlier flag decides.
std::vector<char> locallyConsistentFixes(const Georeference& g, const GeorefOptions& options,
                                         double window_s = 5.0, std::size_t min_neighbours = 4);

struct OnlineGnssOptions {
  GeorefOptions georef;
  GnssFactorOptions factors;  ///< min_sigma_m (the priors' sigma floor)
  double window_s = 5.0;      ///< locallyConsistentFixes
};

/// GNSS factors for the online pose graph: fixes arrive during the run; at each update the
/// map-to-ENU frame is estimated robustly (estimateGeoreference) from the fixes and the current
/// trajectory, and the gated fixes become position priors in the map frame. Before the frame can be
/// estimated (too few fixes, a straight drive without attitude, ...), none.
class OnlineGnssFactors {
 public:
  explicit OnlineGnssFactors(const OnlineGnssOptions& options = {}) : options_(options) {}
  /// Kept in time order: a fix older than the last (a late resend over the deployment) goes in its
  /// place; in order, as in process, this is a push_back.
  void addFix(const GnssFix& fix);
  /// The receiver's frame in the sensor frame (options.georef.T_sensor_gnss), from the next update.
  void setSensorFromGnss(const Eigen::Isometry3d& T_sensor_gnss) {
    options_.georef.T_sensor_gnss = T_sensor_gnss;
  }
  std::size_t fixes() const { return fixes_.size(); }
  const std::vector<GnssFix>& fixesSoFar() const { return fixes_; }
  /// The priors for `poses` (the current map-frame trajectory), or nullopt while the frame cannot
  /// be estimated (lastRefusal() says why). Throws ConfigError for a bad origin.
  std::optional<std::vector<graph::PositionPrior>> priors(const Trajectory& poses);
  /// The last successful estimate (of the trajectory it was given).
  const std::optional<Georeference>& georeference() const { return georeference_; }
  const std::string& lastRefusal() const { return refusal_; }
  std::size_t estimates() const { return estimates_; }
  std::size_t gatedOut() const { return gated_out_; }  ///< paired fixes left out by the last update

 private:
  OnlineGnssOptions options_;
  std::vector<GnssFix> fixes_;
  std::optional<Georeference> georeference_;
  std::string refusal_;
  std::size_t estimates_ = 0, gated_out_ = 0;
};

/// One bend: `g` estimated with `options` on a trajectory anchored like `poses` (its inliers, or
/// with all_fixes every fix it paired, and T_enu_map). Throws suma::Error from the pose graph for
/// invalid input.
GnssFactorResult bendOntoGnss(const Trajectory& poses, const Georeference& g, const GeorefOptions& options,
                              const GnssFactorOptions& factor_options = {}, bool all_fixes = false);

/// Whether the rigid georeference `g` leaves something for GNSS factors to correct: more than
/// `max_outlier_fraction` of the paired fixes rejected, or a horizontal residual RMS per axis above
/// `max_residual_ratio` times the fixes' median stated accuracy. A reason when so, nullopt when the
/// rigid transform explains the fixes (bending a well-closed trajectory onto noisy fixes only adds
/// their noise: docs/benchmarks.md).
std::optional<std::string> gnssFactorsNeeded(const Georeference& g, double max_outlier_fraction = 0.2,
                                             double max_residual_ratio = 1.5);

/// The rigid georeference of `poses`, then rounds of bending and re-fitting (max_rounds). Throws
/// GeorefError like estimateGeoreference.
GnssFactorResult georeferenceWithGnssFactors(const Trajectory& poses, const std::vector<GnssFix>& fixes,
                                             const GeorefOptions& options,
                                             const GnssFactorOptions& factor_options = {});

}  // namespace suma::geo
