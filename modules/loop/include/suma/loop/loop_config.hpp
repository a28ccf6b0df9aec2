#pragma once
// Parameters of loop closure (paper step 4), defaults from the method's reference values where it
// gives them; the others are ours, with their reasons in docs/decisions.md.
#include <cstdint>

namespace suma::loop {

struct LoopConfig {
  bool enabled = true;
  // Candidate search (host): the nearest old pose within search_radius_m that is at least
  // min_age_scans old and was left more than min_travel_m of travel ago.
  double search_radius_m = 50.0;
  std::uint32_t min_age_scans = 100;
  double min_travel_m = 50.0;
  std::uint32_t search_every_scans = 5;  ///< without a pending loop, one search per this many scans

  // One alignment of the current scan against the inactive map's view, which draws the surfels
  // alive within old_view_window_scans of the candidate (0: the whole inactive map): the map as it
  // was there, not every later pass's layer, at a cost bounded by what was seen around the
  // candidate instead of by the map (docs/decisions.md 96).
  std::uint32_t old_view_window_scans = 100;
  std::uint32_t max_icp_iterations = 20;
  double min_inlier_ratio = 0.3;  ///< ICP inliers / valid data pixels
  double max_rms_m = 0.2;         ///< RMS point-to-plane residual over the inliers
  /// The loop may correct the odometry by at most drift_min_m + drift_fraction x the travel since
  /// the candidate (the odometry drifts ~1-2 % on real drives): farther is an aliased place.
  double drift_min_m = 3.0;
  double drift_fraction = 0.05;
  double max_correction_deg = 20.0;

  // Map-based criterion: the residual against the composed view (new map, gaps filled from the old
  // at the loop hypothesis) is not worse than against the new map alone (the original's ratios).
  double max_residual_ratio = 1.15;
  double min_valid_ratio = 0.95;
  double max_outlier_ratio = 1.1;
  double outlier_fraction_floor = 0.02;  ///< outlier fractions below this count as this (noise)

  // Verification over the following scans: each predicts the loop transform by odometry and aligns
  // from the prediction; verify_scans agreeing scans confirm the loop, one disagreeing rejects it.
  std::uint32_t verify_scans = 5;
  double verify_translation_m = 0.3;
  double verify_rotation_deg = 1.5;
  std::uint32_t cooldown_scans = 20;  ///< after a confirmed loop, no search for this many scans
};

}  // namespace suma::loop
