// suma sim: a procedural city driven through with a simulated LiDAR, written as a KITTI sequence.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "run_outputs.hpp"
#include "suma/core/errors.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/dataset_writer.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/routes.hpp"

namespace suma::cli {

namespace {

namespace fs = std::filesystem;

const char* kHelp = R"(usage: suma sim --out DIR [options]

Generates a procedural city (street grid, facades with recesses, doors and balconies, kerbs, poles,
signs, parked cars, trees and hedges on sloped ground), drives a route through it and simulates a
rotating LiDAR at 10 Hz. Writes the KITTI odometry layout (docs/simulator.md):
  DIR/sequences/00/velodyne/NNNNNN.bin, times.txt, calib.txt   the scans (suma run DIR/sequences/00)
  DIR/poses/00.txt                 ground truth (KITTI: cam0 frame, first pose identity)
  DIR/poses_world_velodyne.txt     the simulated poses, velodyne frame, city frame
  DIR/gnss.csv                     simulated GNSS fixes (noise, bias, an outage)

  --out DIR        output directory (created; existing scans are replaced)
  --route R        block (default), eight, revisit, ladder, or a KITTI pose file FILE.txt
  --scans N        number of scans (default: one lap of a built-in route, all poses of a file)
  --seed S         city, noise and GNSS seed (default 1)
  --sensor S       kitti_hdl64 (default), vlp16, os1_64, os1_128
  --speed M_S      speed on built-in routes, m/s (default 8)
  --origin LAT,LON GNSS origin of the city frame (default 49.0,8.4)
  --threads N      ray-casting threads (default 2)
  --block M        block edge kerb to kerb, m (default 60, at least 30)
  --street M       road width, m (default 14)
  --identical-blocks  every block the same (a city that aliases: for false-loop tests)
)";

std::uint64_t parseSeed(const std::string& s) {
  try {
    std::size_t used = 0;
    const unsigned long long v = std::stoull(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw UsageError("--seed expects a non-negative integer, got '" + s + "'");
}

double parseDouble(const std::string& name, const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw UsageError(name + " expects a number, got '" + s + "'");
}

}  // namespace

int cmdSim(const std::vector<std::string>& argv) {
  Args args(argv,
            {"--out", "--route", "--scans", "--seed", "--sensor", "--speed", "--origin", "--threads", "--block",
             "--street"},
            {"--identical-blocks", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const auto out_dir = args.value("--out");
  if (!out_dir) throw UsageError("--out DIR is required");
  const int scans = args.intValue("--scans", 0);
  if (scans < 0) throw UsageError("--scans must not be negative (0: the whole route)");
  const std::uint64_t seed = parseSeed(args.value("--seed", "1"));
  const sim::LidarModel model = sim::LidarModel::preset(args.value("--sensor", "kitti_hdl64"));
  const std::string route = args.value("--route", "block");
  sim::GnssOptions gnss;
  gnss.seed = seed;
  if (auto o = args.value("--origin")) {
    const auto comma = o->find(',');
    if (comma == std::string::npos) throw UsageError("--origin expects LAT,LON");
    gnss.origin_lat_deg = parseDouble("--origin", o->substr(0, comma));
    gnss.origin_lon_deg = parseDouble("--origin", o->substr(comma + 1));
    if (std::abs(gnss.origin_lat_deg) > 85.0 || std::abs(gnss.origin_lon_deg) > 180.0) {
      throw ConfigError("--origin out of range (|lat| <= 85, |lon| <= 180)");
    }
  }

  sim::CityOptions city;
  city.seed = seed;
  city.block_m = parseDouble("--block", args.value("--block", "60"));
  city.street_m = parseDouble("--street", args.value("--street", "14"));
  city.identical_blocks = args.flag("--identical-blocks");
  Trajectory poses;
  const bool from_file = fs::path(route).extension() == ".txt";
  if (from_file) {
    if (args.value("--speed")) throw UsageError("--speed applies to built-in routes only (a pose file has its own)");
    poses = sim::kittiFileRoute(route, static_cast<std::size_t>(scans));
    city.ground = sim::groundUnderRoute(poses);
    for (const auto& p : poses) city.corridor.push_back(p.T_world_sensor.translation().head<2>());
  } else {
    sim::RouteOptions ro;
    ro.speed_mps = parseDouble("--speed", args.value("--speed", "8"));
    ro.scans = static_cast<std::size_t>(scans);
    poses = sim::sampleRoute(sim::builtinWaypoints(route, city.pitch()), city.ground, ro);
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : poses) {
    lo = lo.cwiseMin(p.T_world_sensor.translation().head<2>());
    hi = hi.cwiseMax(p.T_world_sensor.translation().head<2>());
  }
  const double margin = model.max_range_m + 10.0;
  city.area = Eigen::Vector4d(lo.x() - margin, lo.y() - margin, hi.x() + margin, hi.y() + margin);

  const auto t0 = std::chrono::steady_clock::now();
  const sim::Scene scene = sim::generateCity(city);
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "suma sim: city of " << scene.boxes().size() << " boxes and " << scene.triangles().size()
            << " ground triangles in " << gen_s << " s; " << poses.size() << " scans of " << model.name
            << " on route " << route << std::endl;

  sim::KittiDatasetWriter writer(*out_dir);
  sim::ScanOptions so;
  so.seed = seed;
  so.threads = args.intValue("--threads", 2);
  if (so.threads < 1) throw UsageError("--threads must be at least 1");
  Progress progress(poses.size());
  std::size_t points = 0;
  const auto t1 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    so.scan_index = i;
    Scan scan = sim::simulateScan(scene, model, poses[i].T_world_sensor, so);
    scan.timestamp_s = poses[i].timestamp_s;
    points += scan.points.size();
    writer.writeScan(i, scan);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    progress.update(i + 1, el > 0 ? static_cast<double>(i + 1) / el : 0.0);
  }
  progress.finish();
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  writer.finish(poses, sim::simulateGnss(poses, gnss));
  std::cout << "suma sim: " << poses.size() << " scans in " << sim_s << " s: "
            << static_cast<double>(poses.size()) / sim_s << " scans/s, "
            << points / std::max<std::size_t>(1, poses.size()) << " points per scan, " << so.threads
            << " threads\n  sequence in " << writer.sequenceDir() << "\n";
  return 0;
}

}  // namespace suma::cli
