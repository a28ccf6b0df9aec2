#pragma once
// Parameters of the surfel map (paper step 5), defaults from the method's reference values.
#include <cstdint>

namespace suma::mapping {

struct MapConfig {
  std::uint32_t capacity =
      2'750'000;  ///< surfels on the GPU (48 bytes each, two buffers: 264 MB; lavapipe: <= 2.79 M)
  std::uint32_t active_window_scans = 100;  ///< surfels updated within this many scans are active
  std::uint32_t max_splat_px = 1;           ///< cap of a splat's half-size in pixels (3 x 3 at most)
  double model_max_range_m = 100.0;         ///< model views render surfels up to this range
  double max_distance_m = 0.2;              ///< compatibility: point-to-plane distance
  double max_normal_angle_deg = 45.0;       ///< compatibility: angle between normals
  double p_stable = 0.6;                    ///< stability log-odds update
  double sigma_angle_rad = 1.0;
  double sigma_distance_m = 1.0;
  double stability_max = 10.0;         ///< log-odds bound
  double stability_stable = 1.0;       ///< at or above: stable (about 2 confirmations)
  double stability_remove = -1.0;      ///< below: removed
  double stability_penalty = 0.405;    ///< subtracted when contradicted (log-odds of 0.6)
  std::uint32_t unstable_max_age = 3;  ///< unstable surfels older than this (scans) go
  double min_radius_m = 0.05;
  double max_radius_m = 0.3;  ///< the reference uses 1.0; smaller discs render a truer model (decision 39)
  std::uint32_t compact_every = 10;  ///< compaction period (scans)
  /// Active area (bounded GPU memory): at compaction, inactive surfels whose creating scan's pose
  /// lies farther than active_area_radius_m + offload_hysteresis_m (3D, current poses) from the
  /// sensor move to host memory; they come back when that pose is within active_area_radius_m
  /// again. 0 disables offload (every surfel stays on the GPU, the oldest are evicted under pressure).
  /// The loop search radius (loops.search_radius_m): the old map around every candidate stays on the
  /// GPU, and revisits fit the capacity (was 150 m; docs/decisions.md 114).
  double active_area_radius_m = 50.0;
  /// No back-and-forth of poses on the border: what came back stays until twice the radius (a city
  /// block driven in laps never leaves; was 10 m, decision 114).
  double offload_hysteresis_m = 50.0;
  /// Offload period (scans; at every compaction while the map is more than half full; decision 97):
  /// the offload visits only the blocks that can hold a far surfel and leaves their slots empty
  /// until a compaction needs the room (decision 112); returns are checked at every compaction.
  std::uint32_t offload_every_scans = 50;
  /// Host memory for the offloaded map: beyond it, the oldest scans' surfels go to a temporary
  /// spill file and are read back when they return or at export (docs/decisions.md 37). 0: no limit.
  double host_memory_mib = 256.0;
  /// Tracking renders only stable surfels (stability >= stability_stable), so that moving objects,
  /// which never get confirmed, do not pull the odometry; the first bootstrap_scans use all surfels.
  bool track_stable_only = true;
  std::uint32_t bootstrap_scans = 3;
};

/// The first scan whose surfels are active at `scan`: those updated within the last
/// active_window_scans scans (the GPU passes and the CPU references take it from here).
inline std::uint32_t activeSince(const MapConfig& c, std::uint32_t scan) {
  return scan >= c.active_window_scans ? scan - c.active_window_scans + 1 : 0;
}

}  // namespace suma::mapping
