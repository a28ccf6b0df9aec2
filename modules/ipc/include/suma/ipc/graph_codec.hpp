#pragma once
// The pose-graph side of the process boundary: suma::PoseGraphEdge <-> pose_graph_edge_t, corrected
// poses <-> corrected_poses_t, and a decode that reports failure instead of printing or throwing.
// Channel names of the deployment: lcmtypes/README.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/gnss.hpp"
#include "suma/core/pose_graph_edge.hpp"
#include "suma/core/scan.hpp"
#include "suma/corrected_poses_t.hpp"
#include "suma/edge_ack_t.hpp"
#include "suma/gnss_t.hpp"
#include "suma/map_points_t.hpp"
#include "suma/pose_graph_edge_t.hpp"
#include "suma/pose_t.hpp"
#include "suma/scan_ack_t.hpp"
#include "suma/scan_end_t.hpp"
#include "suma/scan_t.hpp"
#include "suma/status_t.hpp"

namespace suma::ipc {

inline constexpr const char* kPoseChannel = "SUMA_ODOMETRY_POSE";
inline constexpr const char* kEdgeChannel = "SUMA_GRAPH_EDGE";
inline constexpr const char* kAckChannel = "SUMA_GRAPH_ACK";
inline constexpr const char* kCorrectionsChannel = "SUMA_GRAPH_POSES";
inline constexpr const char* kStatusChannel = "SUMA_STATUS";
inline constexpr const char* kGnssChannel = "SUMA_GNSS";
inline constexpr const char* kMapPointsChannel = "SUMA_MAP_POINTS";

/// An edge as it travels: the edge, its place in the stream, the sender's estimate of its `from`
/// pose (the optimiser's anchor for the first pose of its graph), the scans' times, and the GNSS
/// fixes the optimiser adds before the edge (lcmtypes/pose_graph_edge_t.lcm, decision 104).
struct WireEdge {
  std::int64_t seq = 0;
  std::int64_t utime = 0;
  PoseGraphEdge edge;
  Eigen::Isometry3d T_world_from = Eigen::Isometry3d::Identity();
  double from_time_s = 0.0;
  double to_time_s = 0.0;
  std::vector<GnssFix> fixes;
  /// The antenna calibration, carried by every fix (sensor_from_gnss); nullopt: unknown, or no fixes.
  std::optional<Eigen::Isometry3d> T_sensor_gnss;
  /// A FIXES entry: no edge (`edge` unused), the last fixes of a run; the optimiser updates its GNSS
  /// factors at once and publishes the result.
  bool fixes_only = false;
};

pose_graph_edge_t toMessage(const WireEdge& edge);
/// Throws InputError(channel, seq, ...) when the message cannot be an edge: negative seq, ids outside
/// 0..2^32-1, unknown kind, non-finite numbers or times, a quaternion that is not of unit length
/// (1e-6), num_fixes negative or not the fixes' count, a fix no receiver could send (gnss_codec).
WireEdge fromMessage(const pose_graph_edge_t& msg, const std::string& channel = kEdgeChannel);

/// Corrected poses of a graph revision.
struct Corrections {
  std::int64_t revision = 0;
  std::int64_t edge_seq = -1;  ///< the highest edge seq the optimiser had when it published
  std::int64_t utime = 0;
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> poses;
};

corrected_poses_t toMessage(const Corrections& corrections);
/// Throws InputError(channel, revision, ...) for inconsistent sizes, bad ids, non-finite values
/// or non-unit quaternions.
Corrections fromMessage(const corrected_poses_t& msg, const std::string& channel = kCorrectionsChannel);

/// T as x y z qw qx qy qz, and back (the quaternion normalised; the caller checks it first).
void poseToArray(const Eigen::Isometry3d& T, double* out7);
/// map_points_t of a scan's points moved to the map frame by T_world_sensor, every k-th point so
/// that at most max_points travel (lcmtypes/map_points_t.lcm; the odometry's map stream).
map_points_t mapPointsMessage(const Scan& scan, const Eigen::Isometry3d& T_world_sensor, std::int64_t scan_id,
                              std::int64_t utime, std::size_t max_points);
/// map_points_t of points already in the map frame (the surfels a map gained), every k-th so that at
/// most max_points travel; total_points = world.size(). With `scan`, its points at T_world_sensor
/// as the message's current scan (scan_xyz), at most max_scan_points of them.
map_points_t mapPointsMessage(const std::vector<Eigen::Vector3f>& world, std::int64_t scan_id,
                              std::int64_t utime, std::size_t max_points, const Scan* scan = nullptr,
                              const Eigen::Isometry3d& T_world_sensor = Eigen::Isometry3d::Identity(),
                              std::size_t max_scan_points = 2000);
Eigen::Isometry3d poseFromArray(const double* in7);

/// Decodes `size` bytes as an LCM message of type T: nullopt when the bytes are not exactly one
/// such message (wrong type, truncated, trailing bytes, or array lengths the bytes cannot hold).
/// Never prints, never throws.
template <class T>
std::optional<T> decode(const void* data, std::size_t size);

}  // namespace suma::ipc
