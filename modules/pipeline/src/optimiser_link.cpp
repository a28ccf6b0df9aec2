#include "suma/pipeline/optimiser_link.hpp"

#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace suma::pipeline {

OptimiserLink::OptimiserLink(const OptimiserLinkOptions& options)
    : options_(options), optimiser_(options.optimise) {
  if (options_.gnss || options_.gnss_from_first_fix)
    gnss_ = std::make_unique<geo::OnlineGnssFactors>(options_.gnss_options);
  gnss_active_ = options_.gnss;
}

void OptimiserLink::addPose(std::uint32_t id, double timestamp_s, const Eigen::Isometry3d& T_world_scan) {
  optimiser_.addPose(id, T_world_scan);
  if (!gnss_) return;
  const auto it = index_.find(id);
  if (it != index_.end()) {
    trajectory_[it->second].T_world_sensor = T_world_scan;
    return;
  }
  index_.emplace(id, trajectory_.size());
  trajectory_.push_back({timestamp_s, T_world_scan});
  if (dead_reckoning_.empty()) dead_reckoning_.push_back(trajectory_.back());
}

void OptimiserLink::addFix(const GnssFix& fix) {
  if (!gnss_) return;
  if (!gnss_active_) {
    // From here on the deterministic schedule: a loop optimisation in flight is taken at the first
    // update, the updates are counted from this fix.
    gnss_active_ = true;
    since_update_ = 0;
  }
  gnss_->addFix(fix);
  ++gnss_stats_.fixes;
}

void OptimiserLink::setGnssCalibration(const Eigen::Isometry3d& T_sensor_gnss) {
  options_.gnss_options.georef.T_sensor_gnss = T_sensor_gnss;
  if (gnss_) gnss_->setSensorFromGnss(T_sensor_gnss);
}

void OptimiserLink::takeFromOptimiser() {
  optimiser_.waitIdle();
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> c = optimiser_.takeCorrections();
  if (c.empty()) return;
  for (const auto& [id, T] : c) {
    const auto it = index_.find(id);
    if (it != index_.end()) trajectory_[it->second].T_world_sensor = T;
  }
  pending_ = std::move(c);  // every pose so far: replaces a list the caller has not taken
}

void OptimiserLink::updateGnss() {
  if (!gnss_active_) return;
  const auto t0 = std::chrono::steady_clock::now();
  since_update_ = 0;
  // Deterministic schedule (decision 86): the previous optimisation's result is taken here, on the
  // tracking thread, and handed to the caller at its next takeCorrections(); the new optimisation's
  // snapshot is this call's state, whatever the threads' timing.
  takeFromOptimiser();
  gnss_stats_.wait_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::optional<std::vector<graph::PositionPrior>> priors = gnss_->priors(trajectory_);
  if (priors && !drift_ && !options_.gnss_odometry_sigma_m && dead_reckoning_.size() >= 2) {
    // The drift test on the odometry alone (not on the bent poses, which the fixes explain by
    // construction); once it fails the odometry is loosened for good (no oscillation).
    try {
      const geo::Georeference rigid =
          geo::estimateGeoreference(dead_reckoning_, gnss_->fixesSoFar(), options_.gnss_options.georef);
      if (const std::optional<std::string> why = geo::gnssFactorsNeeded(rigid)) {
        drift_ = true;
        gnss_stats_.drift_scan = static_cast<std::uint32_t>(dead_reckoning_.size() - 1);
        gnss_stats_.drift_reason = *why;
      }
    } catch (const geo::GeorefError&) {
      // the odometry alone cannot be placed: it drifts beyond what the robust fit accepts
      drift_ = true;
      gnss_stats_.drift_scan = static_cast<std::uint32_t>(dead_reckoning_.size() - 1);
      gnss_stats_.drift_reason = "the odometry alone does not fit the fixes";
    }
  }
  // Decision 110: without drift the rigid transform explains the fixes and priors could only add
  // their errors (a receiver's wandering bias above all, which independent priors cannot express),
  // so they wait for the drift test; from then on the odometry counts at the edges' calibration.
  // A forced sigma applies them from the first estimate.
  const bool apply = options_.gnss_odometry_sigma_m.has_value() || drift_;
  const double sigma =
      options_.gnss_odometry_sigma_m ? *options_.gnss_odometry_sigma_m : options_.edge_sigma_m;
  if (priors) {
    gnss_stats_.refusal.clear();
    ++gnss_stats_.updates;
    if (!gnss_stats_.first_scan) gnss_stats_.first_scan = static_cast<std::uint32_t>(trajectory_.size() - 1);
    gnss_stats_.gated_out = gnss_->gatedOut();
    if (!apply) priors.reset();  // the frame is estimated, the graph stays as without GNSS
  } else {
    gnss_stats_.refusal = gnss_->lastRefusal();
  }
  if (priors) setPriors(std::move(*priors), sigma);
  if (priors || loop_pending_) {
    loop_pending_ = false;
    optimiser_.requestOptimisationAndWaitForSnapshot();
  }
  gnss_stats_.update_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void OptimiserLink::setPriors(std::vector<graph::PositionPrior> priors, double sigma) {
  // Edges calibrated at edge_sigma_m, odometry trusted at `sigma`: the priors' weight relative to
  // them is (sigma / edge_sigma_m)^2, and the Cauchy width follows (the same problem as edges
  // re-weighted, loops untouched).
  const double w = (sigma / options_.edge_sigma_m) * (sigma / options_.edge_sigma_m);
  for (graph::PositionPrior& p : priors) p.information *= w;
  graph::OptimiseOptions oo = options_.optimise;
  oo.prior_cauchy_c = options_.optimise.prior_cauchy_c * std::sqrt(w);
  oo.reanchor_lowest = true;  // the priors' frame is re-estimated at each update: free in the graph
  optimiser_.setOptions(oo);
  gnss_stats_.odometry_sigma_m = sigma;
  gnss_stats_.priors = priors.size();
  if (!gnss_stats_.priors_from_scan)
    gnss_stats_.priors_from_scan = static_cast<std::uint32_t>(trajectory_.size() - 1);
  optimiser_.setPositionPriors(std::move(priors));
}

OnlineGnssStats OptimiserLink::gnssStats() const {
  OnlineGnssStats s = gnss_stats_;
  s.downweighted = 0;
  for (const double w : optimiser_.lastPriorWeights()) s.downweighted += w < 0.1;
  return s;
}

std::optional<geo::Georeference> OptimiserLink::gnssGeoreference() const {
  if (!gnss_) return std::nullopt;
  return gnss_->georeference();
}

Matrix6d OptimiserLink::calibratedInformation(const Matrix6d& icp, double sigma_m) {
  const Eigen::Matrix3d Htt = 0.5 * (icp.topLeftCorner<3, 3>() + icp.topLeftCorner<3, 3>().transpose());
  const double lambda_max =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Htt, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  if (!(lambda_max > 0.0)) return Matrix6d::Zero();  // tracking lost: the edge constrains nothing
  const Matrix6d sym = 0.5 * (icp + icp.transpose());
  return sym / (lambda_max * sigma_m * sigma_m);
}

void OptimiserLink::addEdge(const PoseGraphEdge& edge) {
  PoseGraphEdge e = edge;
  const bool odometry = edge.kind != PoseGraphEdge::Kind::Loop;
  e.information = calibratedInformation(edge.information, options_.edge_sigma_m);
  if (gnss_ && odometry && edge.to == dead_reckoning_.size() && edge.from + 1 == edge.to &&
      edge.to < trajectory_.size()) {
    dead_reckoning_.push_back({trajectory_[edge.to].timestamp_s,
                               orthonormalised(dead_reckoning_.back().T_world_sensor * edge.T_from_to)});
  }
  optimiser_.addEdge(e);
  // After the scan's odometry edge (never between a pose and its edge: a snapshot would hold a
  // pose that nothing constrains).
  if (gnss_active_ && odometry && ++since_update_ >= options_.gnss_every_scans) updateGnss();
  if (edge.kind == PoseGraphEdge::Kind::Loop) {
    ++loop_edges_;
    if (gnss_active_) {
      loop_pending_ = true;  // optimised at the next GNSS update (deterministic schedule)
    } else {
      optimiser_.requestOptimisation();
    }
  }
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> OptimiserLink::takeCorrections() {
  if (!gnss_active_) {
    std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> c = optimiser_.takeCorrections();
    if (gnss_) {  // tracking for a later first fix: the trajectory copy follows the caller's
      for (const auto& [id, T] : c) {
        const auto it = index_.find(id);
        if (it != index_.end()) trajectory_[it->second].T_world_sensor = T;
      }
    }
    return c;
  }
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
  out.swap(pending_);
  return out;
}

void OptimiserLink::waitIdle() {
  if (!gnss_active_) {
    optimiser_.waitIdle();
    return;
  }
  if (loop_pending_) {
    loop_pending_ = false;
    optimiser_.requestOptimisation();
  }
  takeFromOptimiser();
}

void OptimiserLink::requestOptimisation() { optimiser_.requestOptimisation(); }

}  // namespace suma::pipeline
