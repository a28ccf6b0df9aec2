#pragma once
// The KITTI odometry metric (the devkit's evaluate_odometry.cpp): relative errors over segments of
// fixed travelled length, pooled over all segments. See docs/eval.md for the formulas.
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/trajectory.hpp"

namespace suma::eval {

struct SegmentOptions {
  std::vector<double> lengths_m{100, 200, 300, 400, 500, 600, 700, 800};
  std::size_t step = 10;  ///< a segment starts at every step-th frame (devkit: 10 = once a second)

  /// The devkit: 100, 200, ..., 800 m, every 10th frame.
  static SegmentOptions devkit() { return {}; }
  /// Short drives: 10, 20, 30, 40, 50 m, starting at every frame.
  static SegmentOptions shortDrives() { return {{10, 20, 30, 40, 50}, 1}; }
  /// Throws ConfigError for no lengths, a length that is not finite and > 0, or step 0.
  void validate() const;
};

struct SegmentError {
  std::size_t first = 0;  ///< first frame
  std::size_t last = 0;   ///< first frame whose travelled distance exceeds first's + length
  double length_m = 0;
  double t_err = 0;  ///< |translation error| / length (m per m)
  double r_err = 0;  ///< rotation error angle / length (rad per m)
  /// The translation of the error inv(G) D, divided by the length, signed: its axes are the ground
  /// truth's sensor axes at the segment's end (velodyne: x forward, y left, z up). |t_err_xyz| = t_err.
  Eigen::Vector3d t_err_xyz = Eigen::Vector3d::Zero();
};

/// Mean errors of the segments of one length (NaN when none fits).
struct LengthRow {
  double length_m = 0;
  std::size_t segments = 0;
  double t_err = std::numeric_limits<double>::quiet_NaN();
  double r_err = std::numeric_limits<double>::quiet_NaN();
};

struct SegmentMetric {
  SegmentOptions options;
  std::vector<SegmentError> segments;
  std::vector<LengthRow> per_length;
  double t_err = std::numeric_limits<double>::quiet_NaN();  ///< mean over ALL segments (m per m)
  double r_err = std::numeric_limits<double>::quiet_NaN();  ///< mean over ALL segments (rad per m)
  /// Mean of the segments' signed t_err_xyz (NaN when none fits): a systematic direction of the
  /// error (e.g. too short forward, or a sideways slip) that t_err, a mean of norms, cannot show.
  Eigen::Vector3d t_err_xyz = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());

  static double percent(double t_err) { return 100.0 * t_err; }
  static double degPer100m(double r_err);
};

/// dist[i]: distance travelled along `gt` from frame 0 to frame i (sum of consecutive steps).
std::vector<double> trajectoryDistances(const Trajectory& gt);

/// The first frame i >= first with dist[i] > dist[first] + length (strictly, as the devkit), if any.
std::optional<std::size_t> lastFrameOfSegment(const std::vector<double>& dist, std::size_t first,
                                              double length_m);

/// Rotation angle of R in [0, pi]: atan2(|axis part| / 2, (trace - 1) / 2). The same angle as the
/// devkit's acos(clamp((trace - 1) / 2)), without acos's loss of precision near 0 (exactly 0 for R = I).
double rotationAngle(const Eigen::Matrix3d& R);

/// The error of one segment: inv(inv(G_f) G_l) * (inv(E_f) E_l), divided by the length.
SegmentError segmentError(const Trajectory& est, const Trajectory& gt, std::size_t first, std::size_t last,
                          double length_m);

/// Every segment of every length; est[i] and gt[i] must be the same instant (equal sizes).
SegmentMetric computeSegmentMetric(const Trajectory& est, const Trajectory& gt,
                                   const SegmentOptions& options = SegmentOptions::devkit());

}  // namespace suma::eval
