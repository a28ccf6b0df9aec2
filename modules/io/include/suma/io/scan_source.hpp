#pragma once
// One interface for every offline scan source (KITTI odometry, KITTI raw, MRPT rawlogs). Sources
// stream: scan i is read from disk when asked for; nothing holds a whole sequence in memory.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"
#include "suma/core/trajectory.hpp"

namespace suma::io {

/// KITTI's HDL-64E places its points this much below where they are (degrees of elevation, every
/// beam): what SourceOptions::kitti_vertical_correction raises them by, and what the simulator's
/// kitti_hdl64 casts its beams above its table by (decision 116; defined in core, whose kitti_hdl64
/// image rows are raised by it, decision 118).
inline constexpr double kKittiVerticalCorrectionDeg = kKittiHdl64ElevationCorrectionDeg;

struct SourceOptions {
  /// MRPT rawlogs: the sensor label of the LiDAR to use; empty picks the only one (several: error).
  std::string sensor_label;
  /// KITTI: raise every point's elevation by kKittiVerticalCorrectionDeg (the intrinsic error of
  /// KITTI's HDL-64E that the field's KITTI loaders correct). On by default: docs/decisions.md 116
  /// (off before, decision 24).
  bool kitti_vertical_correction = true;
  /// KITTI odometry: ground-truth pose file; empty looks for <seq>/../../poses/<seq>.txt.
  std::string kitti_poses_file;
};

/// What a recording says about its sensor: a preset name (core SensorGeometry::preset) and where
/// that came from, for the log ("CObservationVelodyneScan model byte 0x22: VLP-16").
struct SensorHint {
  std::string preset;
  std::string reason;
};

class ScanSource {
 public:
  virtual ~ScanSource() = default;

  /// Number of scans.
  virtual std::size_t size() const = 0;
  /// Scan i with its timestamp (and per-point times where the source has them). Throws InputError
  /// naming the file and frame i for a bad scan (truncated, NaN/Inf, empty). Not thread-safe: one
  /// reader at a time (the Prefetcher's thread).
  virtual Scan read(std::size_t i) const = 0;
  /// Timestamp of scan i in seconds, without reading it.
  virtual double timestamp(std::size_t i) const = 0;
  /// Sensor label ("velodyne" for KITTI; the observation's label for rawlogs).
  virtual std::string sensorLabel() const = 0;
  /// One line: format, path, number of scans.
  virtual std::string describe() const = 0;

  /// Ground-truth references in the sensor frame, one pose per scan; the first is the default.
  virtual std::vector<GroundTruth> groundTruth() const { return {}; }
  /// GNSS fixes of the recording (KITTI raw OXTS, rawlog CObservationGPS, a simulated sequence's
  /// gnss.csv two levels above it).
  virtual std::vector<GnssFix> gnss() const { return {}; }
  /// The GNSS receiver's (or INS's) frame in the sensor frame, where a calibration gives it (KITTI raw:
  /// calib_imu_to_velo.txt); its translation is the antenna lever arm.
  virtual std::optional<Eigen::Isometry3d> T_sensor_gnss() const { return std::nullopt; }
  /// Tr: maps velodyne points into the cam0 frame, when a KITTI calibration is known.
  virtual std::optional<Eigen::Isometry3d> T_cam0_velo() const { return std::nullopt; }
  /// The sensor preset the data names, where it names one (a KITTI layout: the HDL-64E; a rawlog:
  /// the Velodyne packets' model byte, a rotating scan's model, or the sensor label).
  virtual std::optional<SensorHint> sensorHint() const { return std::nullopt; }
};

/// Opens `path` by its layout: a KITTI odometry sequence directory (velodyne/, times.txt,
/// calib.txt), a KITTI raw drive directory (velodyne_points/, oxts/, calib files one level up), or an
/// MRPT rawlog (.rawlog, gzip or plain). Throws InputError naming the path and what is wrong.
std::unique_ptr<ScanSource> openSource(const std::string& path, const SourceOptions& options = {});

}  // namespace suma::io
