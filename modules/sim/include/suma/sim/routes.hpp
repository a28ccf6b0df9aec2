#pragma once
// Vehicle trajectories for the simulator, as poses of the LiDAR (x forward, y left, z up) at 10 Hz.
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/trajectory.hpp"
#include "suma/sim/city.hpp"

namespace suma::sim {

constexpr double kScanPeriodS = 0.1;
constexpr double kSensorHeightM = 1.73;  ///< KITTI's Velodyne above the road

/// "block", "eight", "revisit", "ladder".
std::vector<std::string> builtinRouteNames();

/// The closed street-centre polygon of a built-in route, corners at street junctions (multiples of
/// `pitch`). block: one block loop; eight: two diagonal blocks crossed at their shared junction;
/// revisit: a 24-block drive through a 3 x 2 block area passing most streets twice; ladder: out
/// along one street of 4 blocks and back along the parallel one (with identical blocks and a pitch
/// under the loop search radius, the way back looks like the way out: a test of false loops).
std::vector<Eigen::Vector2d> builtinWaypoints(const std::string& name, double pitch);

struct RouteOptions {
  double speed_mps = 8.0;
  double corner_radius_m = 10.0;
  double sensor_height_m = kSensorHeightM;
  std::size_t scans = 0;  ///< 0: one lap; more than a lap goes round again
};

/// Samples a closed polygon at constant speed every 0.1 s, corners rounded by circular arcs, the
/// sensor `sensor_height_m` above `ground`, pitched and rolled with the ground's slope.
Trajectory sampleRoute(const std::vector<Eigen::Vector2d>& polygon, const GroundHeight& ground,
                       const RouteOptions& options);

/// The velodyne -> cam0 transform written to calib.txt (KITTI's axis swap with sequence 00's
/// lever arm) and used to read KITTI pose files.
Eigen::Isometry3d simTrVeloToCam0();

/// A KITTI pose file (cam0 of scan i in cam0 of scan 0: x right, y down, z forward) as velodyne
/// poses, T_velo = Tr^-1 T_cam Tr: x forward, y left, z up. `scans` 0 takes them all; more than the
/// file has is a ConfigError. Timestamps are i * 0.1 s (KITTI poses are already 10 Hz).
Trajectory kittiFileRoute(const std::string& path, std::size_t scans);

/// A pose file's heights made one surface where the route passes a place again. Survey trajectories
/// (KITTI's GPS/INS poses among them) disagree in height between passes: KITTI 02's pass at scan 4194
/// is 4.4 m above its pass at scan 924, 0.3 m beside it, 08's 6.3 m. A simulated city has one ground,
/// which such a route would have as a cliff under the road. Each pose's height becomes a Gaussian
/// (`sigma_m`, out to 3 sigma in xy) blend of its own height and those of the poses nearby that are
/// more than `min_track_gap_m` away along the route (another pass): each neighbour on its own pass
/// adds the pose's own height with its weight, so a place passed once keeps its heights exactly and
/// two passes meet halfway. Orientations are kept. Returns the largest height change, metres.
double reconcileRevisitHeights(Trajectory& route, double sigma_m = 5.0, double min_track_gap_m = 100.0);

/// The ground under a trajectory that does not follow the city's ground: the height of the nearest
/// pose minus `sensor_height_m`.
GroundHeight groundUnderRoute(const Trajectory& route, double sensor_height_m = kSensorHeightM);

}  // namespace suma::sim
