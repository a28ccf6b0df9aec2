#pragma once
// Parsing shared by the KITTI odometry and raw sources (internal to io).
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/scan.hpp"
#include "suma/core/trajectory.hpp"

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

}  // namespace suma::io::detail
