#pragma once
// Writes simulated drives in the KITTI odometry layout, with simulated GNSS fixes:
//
//   OUT/sequences/SEQ/velodyne/NNNNNN.bin   float32 x, y, z, intensity per point (sensor frame)
//   OUT/sequences/SEQ/times.txt             one time per scan, seconds
//   OUT/sequences/SEQ/calib.txt             P0..P3 (KITTI 00 values; no images) and Tr (velo -> cam0)
//   OUT/poses/SEQ.txt                       ground truth, cam0 frame, first pose identity (KITTI)
//   OUT/gnss.csv                            the fixes (io/gnss_csv.hpp: time_s, lat_deg, lon_deg, alt_m, ...)
//   OUT/poses_world_velodyne.txt            the simulated poses (velodyne, city frame)
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/sim/lidar_model.hpp"

namespace suma::sim {

struct GnssOptions {
  std::uint64_t seed = 1;
  double origin_lat_deg = 49.0;  ///< the city origin (x east, y north, z up)
  double origin_lon_deg = 8.4;
  double origin_alt_m = 110.0;
  double white_sigma_m = 0.3;  ///< per-fix horizontal noise, 1-sigma
  double bias_sigma_m = 1.0;   ///< slowly wandering bias (Gauss-Markov, 60 s), 1-sigma
  double outage_s = 15.0;      ///< one outage in the middle third of the drive (none if the drive is short)
  double drop = 0.02;          ///< isolated missing fixes
  /// Multipath: this fraction of the fixes jumps horizontally by outlier_min_m..outlier_max_m in a
  /// random direction (0: none, and the random sequence of the other fixes is the one without).
  double outlier_fraction = 0.0;
  double outlier_min_m = 10.0, outlier_max_m = 30.0;
};

/// One fix per pose (10 Hz), outages left out. Positions from the pose's translation, read as
/// east / north / up metres in the local tangent frame at the origin (WGS84, geo::LocalFrame).
/// `outliers`, when given, receives the indices (into the result) of the multipath fixes.
std::vector<GnssFix> simulateGnss(const Trajectory& poses, const GnssOptions& options,
                                  std::vector<std::size_t>* outliers = nullptr);

class KittiDatasetWriter {
 public:
  /// Creates OUT/sequences/SEQ/velodyne (existing scans there are replaced) and SEQ/sensor.txt:
  /// `model`'s name and its common elevation offset (LidarModel::elevation_bias_deg), which the
  /// KITTI reader takes as the sensor hint and the elevation correction (decision 116).
  KittiDatasetWriter(const std::string& out_dir, const LidarModel& model, const std::string& sequence = "00");
  std::string sequenceDir() const { return seq_dir_; }
  /// Scan i as velodyne/%06d.bin.
  void writeScan(std::size_t i, const Scan& scan) const;
  /// times.txt, calib.txt, poses/SEQ.txt, poses_world_velodyne.txt, gnss.csv.
  void finish(const Trajectory& poses, const std::vector<GnssFix>& gnss) const;
  /// After finish(): the written sequence (its scans read back, bit for bit) and `gnss` as an MRPT
  /// rawlog at `path`, by the io module's writer (suma convert's): CObservationPointCloud per scan,
  /// CObservationGPS per fix. `progress`, when given, is called with (scans written, scans).
  void writeRawlog(const std::string& path, const std::vector<GnssFix>& gnss,
                   const std::function<void(std::size_t, std::size_t)>& progress = {}) const;

 private:
  std::string out_dir_, seq_dir_, sequence_;
};

}  // namespace suma::sim
