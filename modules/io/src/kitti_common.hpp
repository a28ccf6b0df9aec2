#pragma once
// Parsing shared by the KITTI odometry and raw sources (internal to io).
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::io::detail {

/// Lines of a text file; throws InputError if it cannot be opened (`what_file` says what it is).
std::vector<std::string> readLines(const std::string& path, const std::string& what_file);

/// Whitespace-separated doubles of `line`; throws InputError(path, line_no) on a bad number.
std::vector<double> parseNumbers(const std::string& line, const std::string& path, std::size_t line_no);

/// "2011-09-26 14:14:10.901404805" (UTC) -> Unix seconds; throws InputError(path, line_no).
double parseKittiRawTime(const std::string& text, const std::string& path, std::size_t line_no);

/// A 3x4 row-major rigid transform; throws InputError(path, line_no) when not a rotation.
Eigen::Isometry3d isometryFrom3x4(const std::vector<double>& v, const std::string& path, std::size_t line_no);

/// The value of key `key` ("Tr", "R", "T", ...) in a KITTI calibration file "key: v v v ...".
std::vector<double> calibValues(const std::string& path, const std::string& key, std::size_t count);

/// Reads a KITTI .bin scan of a source; an empty scan is an InputError (nothing to track).
Scan readSourceScan(const std::string& file, std::size_t frame, double timestamp_s, bool vertical_correction);

/// Raises every point's elevation by `angle_rad` (KITTI's 0.205 deg intrinsic correction).
void applyVerticalCorrection(Scan& scan, double angle_rad);

/// Checks that timestamps do not go backwards; throws InputError naming the frame.
void checkMonotonic(const std::vector<double>& t, const std::string& path);

inline constexpr double kKittiVerticalCorrectionDeg = 0.205;

/// What both KITTI layouts share: one .bin file and one timestamp per scan, label "velodyne".
class KittiScanSource : public ScanSource {
 public:
  std::size_t size() const override { return files_.size(); }
  Scan read(std::size_t i) const override {
    return readSourceScan(files_.at(i), i, times_.at(i), options_.kitti_vertical_correction);
  }
  double timestamp(std::size_t i) const override { return times_.at(i); }
  std::string sensorLabel() const override { return "velodyne"; }
  /// KITTI's recordings are the HDL-64E's (a simulated drive of another sensor in this layout is
  /// caught by the fit check of the first scan: sensor_fit.hpp).
  std::optional<SensorHint> sensorHint() const override {
    return SensorHint{"kitti_hdl64", "KITTI layout: Velodyne HDL-64E"};
  }

 protected:
  explicit KittiScanSource(const SourceOptions& options) : options_(options) {}
  SourceOptions options_;
  std::vector<std::string> files_;
  std::vector<double> times_;
};

}  // namespace suma::io::detail
