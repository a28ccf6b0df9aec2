#pragma once
// A top view of the ground truth and the (aligned) estimate as an SVG file: equal axis scale, a
// legend, a scale bar. No plotting library.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace suma::eval {

/// Which two world axes span the view. kAuto takes the two along which the ground truth extends
/// most: x-y for velodyne / ENU frames (z up), x-z for KITTI's cam0 frame (y down).
enum class PlotPlane { kAuto, kXY, kXZ, kYZ };

/// Parses "auto", "xy", "xz", "yz"; anything else throws ConfigError.
PlotPlane parsePlotPlane(const std::string& name);

struct PlotInput {
  std::vector<Eigen::Vector3d> gt;   ///< ground-truth positions (world frame of the ground truth)
  std::vector<Eigen::Vector3d> est;  ///< estimated positions, already in that frame (aligned)
  std::string gt_label = "ground truth";
  std::string est_label = "estimate";
  std::string title;
};

/// The SVG document (gt must not be empty).
std::string svgPlot(const PlotInput& input, PlotPlane plane = PlotPlane::kAuto);

/// Writes svgPlot(...) to `path`; throws InputError if it cannot write.
void writeSvgPlot(const std::string& path, const PlotInput& input, PlotPlane plane = PlotPlane::kAuto);

}  // namespace suma::eval
