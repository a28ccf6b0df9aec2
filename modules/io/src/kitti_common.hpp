#pragma once
// Parsing shared by the KITTI odometry and raw sources (internal to io).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::io::detail {

/// Lines of a text file; throws InputError if it cannot be opened (`what_file` says what it is).
std::vector<std::string> readLines(const std::string& path, const std::string& what_file);

/// Whitespace-separated doubles of `line` (0-based `line_no` of `path`); a bad number throws
/// InputError naming the file, the line and `frame` (the scan it belongs to, or InputError::kNoFrame
/// for a file of no one scan: a calibration, sensor.txt).
std::vector<double> parseNumbers(const std::string& line, const std::string& path, std::size_t line_no,
                                 std::int64_t frame);

/// "2011-09-26 14:14:10.901404805" (UTC) -> Unix seconds; throws InputError(path, line_no).
double parseKittiRawTime(const std::string& text, const std::string& path, std::size_t line_no);

/// A 3x4 row-major rigid transform; throws InputError(path, line_no) when not a rotation.
Eigen::Isometry3d isometryFrom3x4(const std::vector<double>& v, const std::string& path, std::size_t line_no);

/// The value of key `key` ("Tr", "R", "T", ...) in a KITTI calibration file "key: v v v ...".
std::vector<double> calibValues(const std::string& path, const std::string& key, std::size_t count);

/// Reads a KITTI .bin scan of a source, every point's elevation raised by `correction_deg` (0:
/// none); an empty scan is an InputError (nothing to track).
Scan readSourceScan(const std::string& file, std::size_t frame, double timestamp_s, double correction_deg);

/// Raises every point's elevation by `angle_rad` (KITTI's 0.205 deg intrinsic correction).
void applyVerticalCorrection(Scan& scan, double angle_rad);

/// Checks that timestamps do not go backwards; throws InputError naming the frame.
void checkMonotonic(const std::vector<double>& t, const std::string& path);

/// What both KITTI layouts share: one .bin file and one timestamp per scan, label "velodyne".
/// KITTI's recordings are the HDL-64E's, their points 0.205 deg low (kKittiVerticalCorrectionDeg,
/// raised by default: SourceOptions). A drive that suma sim wrote in this layout says in the
/// sequence's sensor.txt which sensor it simulated and how far its beams were cast above the points
/// it placed (decision 116): the correction is then that offset, and the hint its sensor.
class KittiScanSource : public ScanSource {
 public:
  std::size_t size() const override { return files_.size(); }
  Scan read(std::size_t i) const override {
    return readSourceScan(files_.at(i), i, times_.at(i),
                          options_.kitti_vertical_correction ? elevation_offset_deg_ : 0.0);
  }
  double timestamp(std::size_t i) const override { return times_.at(i); }
  std::string sensorLabel() const override { return "velodyne"; }
  /// A drive of another sensor in this layout without a sensor.txt is caught by the fit check of
  /// the first scan (sensor_fit.hpp).
  std::optional<SensorHint> sensorHint() const override { return hint_; }

 protected:
  explicit KittiScanSource(const SourceOptions& options) : options_(options) {}
  /// Reads DIR/sensor.txt if there is one ("sensor: NAME" of a SensorGeometry preset,
  /// "elevation_offset_deg: X"; anything else is an InputError naming the file and line).
  void readSensorFile(const std::string& dir);
  SourceOptions options_;
  std::vector<std::string> files_;
  std::vector<double> times_;
  double elevation_offset_deg_ = kKittiVerticalCorrectionDeg;
  SensorHint hint_{"kitti_hdl64", "KITTI layout: Velodyne HDL-64E"};
};

}  // namespace suma::io::detail
