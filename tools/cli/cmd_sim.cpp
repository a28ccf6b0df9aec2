// suma sim: a procedural city driven through with a simulated LiDAR, written as a KITTI sequence.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "args.hpp"
#include "commands.hpp"
#include "run_outputs.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/sim/city.hpp"
#include "suma/sim/dataset_writer.hpp"
#include "suma/sim/lidar_model.hpp"
#include "suma/sim/rings.hpp"
#include "suma/sim/routes.hpp"
#include "suma/sim/vehicles.hpp"
#include "suma/sim/velodyne_pcap.hpp"

namespace suma::cli {

namespace {

namespace fs = std::filesystem;

const char* kHelp = R"(usage: suma sim --out DIR [options]
       suma sim --estimate-elevations DIR[,DIR...]

Generates a procedural city (street grid, facades with recesses, doors and balconies, kerbs, poles,
signs, parked cars, trees and hedges on sloped ground), drives a route through it and simulates a
rotating LiDAR at 10 Hz. Writes the KITTI odometry layout (docs/simulator.md):
  DIR/sequences/00/velodyne/NNNNNN.bin, times.txt, calib.txt   the scans (suma run DIR/sequences/00)
  DIR/sequences/00/sensor.txt      the sensor and its elevation offset, which suma's reader corrects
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
  --motion-distortion  cast each column from the pose interpolated between this scan's pose and the
                   next one by its time in the sweep (starts facing forward, turns clockwise seen
                   from above, 0.1 s); off: every ray from the scan's pose
  --moving-vehicles N  N car-sized boxes driving along the streets at 3-7 m/s (default 0)
  --beam-errors EL,AZ,R  the unit's calibration residuals, 1-sigma per beam: elevation and azimuth
                   in degrees, range offset in metres (fixed per --seed; default 0,0,0)
  --elevation-bias DEG  the unit's common elevation error: every beam cast DEG higher than its
                   table, its point placed on the table (default: kitti_hdl64 0.205, KITTI's
                   HDL-64E, which suma's KITTI readers correct; the other sensors 0; 0: exact)
  --range-noise S[,K]  range noise, 1-sigma: S metres plus K per metre of range (default 0.02,0)
  --rawlog FILE    also write the drive as an MRPT rawlog (the name must contain .rawlog), as
                   suma convert would: every scan and every GNSS fix
  --pcap FILE      also write what a VLP-16 (--sensor vlp16) or an HDL-64E (--sensor kitti_hdl64)
                   puts on the wire: a pcap of its UDP data packets (port 2368; per sweep 75 of the
                   VLP-16, 348 of the HDL-64E) and, before each sweep, a position packet (port 8308)
                   with the simulated fix as $GPRMC (status V in outages); the capture's clock is
                   the simulation's time + 2020-01-01 00:00:00 UTC; with --motion-distortion the
                   raw sweeps a moving sensor sends (suma odometry deskews them by the packets'
                   times: odometry.deskew auto). The HDL-64E's laser elevations
                   go to FILE.db.xml (a Velodyne calibration file). Read it with suma driver
                   --velodyne-pcap FILE (HDL-64E: --velodyne-model HDL64 --velodyne-calibration
                   FILE.db.xml; MRPT 2.5.8 decodes 32 of its 64 lasers), or replay a VLP-16 one
                   onto UDP (MRPT's UDP loop takes ~1000 packets/s: not an HDL-64E's ~3480;
                   docs/simulator.md)
  --gnss-noise M   white GNSS noise per fix, 1-sigma horizontal (vertical 1.5x), m (default 0.3)
  --gnss-bias M    slowly wandering bias (Gauss-Markov, 60 s), 1-sigma, m (default 1)
  --gnss-outage S  one outage in the middle third of the drive, s (default 15)
  --gnss-outliers F  fraction of multipath fixes, jumping 10-30 m horizontally (default 0); their
                   times go to DIR/gnss_outliers.txt
  --gnss-only      write DIR/gnss.csv (and gnss_outliers.txt) for the route, no scans: other GNSS
                   for the same drive (suma export RUN_DIR --fixes DIR/gnss.csv)

  --estimate-elevations DIR[,DIR...]  instead of simulating: fit the 64 beam elevations of the
                   real HDL-64E scans in each KITTI drive or sequence DIR and print the table
                   (how the kitti_hdl64 table was made; docs/simulator.md)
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

/// --estimate-elevations: per-ring fits over every scan of the drives, median per ring.
int estimateElevations(const std::string& list) {
  std::vector<std::string> dirs;
  for (std::size_t a = 0; a <= list.size();) {
    const std::size_t b = std::min(list.find(',', a), list.size());
    if (b > a) dirs.push_back(list.substr(a, b - a));
    a = b + 1;
  }
  if (dirs.empty()) throw UsageError("--estimate-elevations expects DIR[,DIR...], got '" + list + "'");
  std::vector<std::vector<double>> el(64), off(64);
  std::size_t used = 0, skipped = 0;
  for (const auto& dir : dirs) {
    io::SourceOptions as_recorded;  // the table of where the data places its points (decision 116)
    as_recorded.kitti_vertical_correction = false;
    const auto src = io::openSource(dir, as_recorded);
    for (std::size_t i = 0; i < src->size(); ++i) {
      const Scan scan = src->read(i);
      const auto rings = sim::splitRings(scan, 0.0);  // KITTI's rings start and end straight ahead
      if (rings.size() != 64) {
        ++skipped;
        continue;
      }
      ++used;
      for (std::size_t r = 0; r < 64; ++r) {
        const auto f = sim::fitRingElevation(scan, rings[r]);
        if (f.points == 0) continue;
        el[r].push_back(f.elevation_deg);
        off[r].push_back(f.offset_m);
      }
    }
  }
  std::cout << "suma sim --estimate-elevations: " << used << " scans with 64 rings (" << skipped
            << " skipped) from " << dirs.size()
            << " drive(s)\n ring  elevation_deg  spread_deg  offset_m  scans\n";
  double worst = 0.0;
  std::vector<double> table(64);
  for (std::size_t r = 0; r < 64; ++r) {
    table[r] = eval::median(el[r]);
    const double spread = el[r].empty() ? std::nan("")
                                        : *std::max_element(el[r].begin(), el[r].end()) -
                                              *std::min_element(el[r].begin(), el[r].end());
    worst = std::max(worst, spread);
    std::printf(" %4zu  %13.3f  %10.3f  %8.3f  %5zu\n", r, table[r], spread, eval::median(off[r]),
                el[r].size());
  }
  std::printf("largest spread over the scans: %.3f deg\nC++ table, top first:\n", worst);
  for (std::size_t r = 0; r < 64; ++r)
    std::printf("%s%.3f%s", r % 8 == 0 ? "    " : " ", table[r], r % 8 == 7 ? ",\n" : ",");
  return 0;
}

/// What suma sim is asked to do (the options, checked).
struct SimOptions {
  std::string out_dir, route;
  bool from_file = false;  ///< route is a KITTI pose file
  std::size_t scans = 0;   ///< 0: the whole route
  std::uint64_t seed = 1;
  sim::LidarModel model;
  int vehicle_count = 0;
  std::optional<std::string> rawlog;
  std::optional<std::string> pcap;
  bool distortion = false;
  double speed_mps = 8.0;
  int threads = 2;
  sim::GnssOptions gnss;
  sim::CityOptions city;
};

SimOptions simOptions(const Args& args) {
  SimOptions o;
  const auto out_dir = args.value("--out");
  if (!out_dir) throw UsageError("--out DIR is required");
  o.out_dir = *out_dir;
  const int scans = args.intValue("--scans", 0);
  if (scans < 0) throw UsageError("--scans must not be negative (0: the whole route)");
  o.scans = static_cast<std::size_t>(scans);
  o.seed = parseSeed(args.value("--seed", "1"));
  o.model = sim::LidarModel::preset(args.value("--sensor", "kitti_hdl64"));
  o.route = args.value("--route", "block");
  o.from_file = fs::path(o.route).extension() == ".txt";
  o.vehicle_count = args.intValue("--moving-vehicles", 0);
  if (o.vehicle_count < 0 || o.vehicle_count > 10000) {
    throw UsageError("--moving-vehicles expects a number of vehicles from 0 to 10000, got '" +
                     args.value("--moving-vehicles", "") + "'");
  }
  o.rawlog = args.value("--rawlog");
  if (o.rawlog && fs::path(*o.rawlog).filename().string().find(".rawlog") == std::string::npos) {
    throw UsageError("--rawlog " + *o.rawlog +
                     ": the name must contain .rawlog (how suma and MRPT know rawlogs)");
  }
  o.pcap = args.value("--pcap");
  if (o.pcap && !sim::VelodynePcapWriter::modelOf(o.model)) {
    throw UsageError("--pcap writes VLP-16 or HDL-64E packets: it needs --sensor vlp16 or kitti_hdl64, not " +
                     o.model.name);
  }
  o.distortion = args.flag("--motion-distortion");
  if (const auto e = args.doubleList("--beam-errors", 3)) {
    const sim::UnitErrorSizes sizes{(*e)[0], (*e)[1], (*e)[2]};
    if (sizes.elevation_deg < 0.0 || sizes.azimuth_deg < 0.0 || sizes.range_offset_m < 0.0)
      throw UsageError("--beam-errors EL,AZ,R are 1-sigma sizes: none may be negative");
    sim::drawUnitErrors(o.model, sizes, o.seed);
  }
  if (const auto b = args.doubleList("--elevation-bias", 1)) {
    if (!(std::abs((*b)[0]) <= 5.0)) throw UsageError("--elevation-bias DEG: at most 5 degrees either way");
    o.model.elevation_bias_deg = (*b)[0];
  }
  if (const auto n = args.doubleList("--range-noise")) {
    if (n->empty() || n->size() > 2 || (*n)[0] < 0.0 || (n->size() == 2 && (*n)[1] < 0.0))
      throw UsageError("--range-noise expects S or S,K (metres, metres per metre), not negative");
    o.model.range_noise_m = (*n)[0];
    o.model.range_noise_per_m = n->size() == 2 ? (*n)[1] : 0.0;
  }
  o.gnss.seed = o.seed;
  o.gnss.white_sigma_m = args.doubleValue("--gnss-noise", o.gnss.white_sigma_m);
  o.gnss.bias_sigma_m = args.doubleValue("--gnss-bias", o.gnss.bias_sigma_m);
  o.gnss.outage_s = args.doubleValue("--gnss-outage", o.gnss.outage_s);
  o.gnss.outlier_fraction = args.doubleValue("--gnss-outliers", o.gnss.outlier_fraction);
  if (o.gnss.white_sigma_m < 0.0 || o.gnss.bias_sigma_m < 0.0 || o.gnss.outage_s < 0.0)
    throw UsageError("--gnss-noise, --gnss-bias and --gnss-outage must not be negative");
  if (o.gnss.outlier_fraction < 0.0 || o.gnss.outlier_fraction > 1.0)
    throw UsageError("--gnss-outliers is a fraction from 0 to 1");
  if (const auto origin = args.doubleList("--origin", 2)) {
    o.gnss.origin_lat_deg = (*origin)[0];
    o.gnss.origin_lon_deg = (*origin)[1];
    if (std::abs(o.gnss.origin_lat_deg) > 85.0 || std::abs(o.gnss.origin_lon_deg) > 180.0) {
      throw ConfigError("--origin out of range (|lat| <= 85, |lon| <= 180)");
    }
  }
  o.city.seed = o.seed;
  o.city.block_m = args.doubleValue("--block", o.city.block_m);
  o.city.street_m = args.doubleValue("--street", o.city.street_m);
  o.city.identical_blocks = args.flag("--identical-blocks");
  if (o.from_file && args.value("--speed"))
    throw UsageError("--speed applies to built-in routes only (a pose file has its own)");
  o.speed_mps = args.doubleValue("--speed", o.speed_mps);
  o.threads = args.intValue("--threads", o.threads);
  if (o.threads < 1) throw UsageError("--threads must be at least 1");
  return o;
}

/// The drive's poses; fits the city around them (a pose file's ground and corridor, the area).
Trajectory routePoses(const SimOptions& o, sim::CityOptions& city) {
  Trajectory poses;
  if (o.from_file) {
    poses = sim::kittiFileRoute(o.route, o.scans);
    const double moved = sim::reconcileRevisitHeights(poses);
    if (moved > 0.05) {
      std::cerr << "suma sim: the route's passes over the same places differ in height; heights blended "
                   "where it comes back (at most "
                << moved << " m; the written ground truth has them)\n";
    }
    city.ground = sim::groundUnderRoute(poses);
    for (const auto& p : poses) city.corridor.push_back(p.T_world_sensor.translation().head<2>());
  } else {
    sim::RouteOptions ro;
    ro.speed_mps = o.speed_mps;
    ro.scans = o.scans;
    poses = sim::sampleRoute(sim::builtinWaypoints(o.route, city.pitch()), city.ground, ro);
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : poses) {
    lo = lo.cwiseMin(p.T_world_sensor.translation().head<2>());
    hi = hi.cwiseMax(p.T_world_sensor.translation().head<2>());
  }
  const double margin = o.model.max_range_m + 10.0;
  city.area = Eigen::Vector4d(lo.x() - margin, lo.y() - margin, hi.x() + margin, hi.y() + margin);
  return poses;
}

struct DriveResult {
  std::size_t points = 0;
  double seconds = 0.0;
};

/// Casts and writes every scan of the drive (with a progress bar on a terminal).
DriveResult simulateDrive(const SimOptions& o, const Trajectory& poses, const sim::Scene& scene,
                          const sim::MovingVehicles& vehicles, const sim::KittiDatasetWriter& writer,
                          const std::vector<GnssFix>& fixes, sim::VelodynePcapWriter* pcap) {
  sim::ScanOptions so;
  so.seed = o.seed;
  so.threads = o.threads;
  if (o.vehicle_count > 0) so.vehicles = &vehicles;
  Progress progress(poses.size());
  DriveResult r;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    so.scan_index = i;
    so.time_s = poses[i].timestamp_s;
    if (o.distortion) {
      // The sweep ends at the next scan's pose; the last scan goes on with the previous motion.
      const auto& T = poses[i].T_world_sensor;
      so.sweep_end = i + 1 < poses.size() ? poses[i + 1].T_world_sensor
                     : i > 0              ? T * (poses[i - 1].T_world_sensor.inverse() * T)
                                          : T;
    }
    Scan scan = sim::simulateScan(scene, o.model, poses[i].T_world_sensor, so);
    scan.timestamp_s = poses[i].timestamp_s;
    r.points += scan.points.size();
    writer.writeScan(i, scan);
    if (pcap) {
      std::optional<GnssFix> fix;  // the fix of this pose's time, if the receiver had one
      const auto it = std::lower_bound(fixes.begin(), fixes.end(), scan.timestamp_s - 1e-6,
                                       [](const GnssFix& f, double t) { return f.timestamp_s < t; });
      if (it != fixes.end() && std::abs(it->timestamp_s - scan.timestamp_s) < 1e-6) fix = *it;
      pcap->writeSweep(scan, scan.timestamp_s, fix);
    }
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.update(i + 1, el > 0 ? static_cast<double>(i + 1) / el : 0.0);
  }
  progress.finish();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

int cmdSim(const std::vector<std::string>& argv) {
  Args args(argv,
            {"--out",
             "--route",
             "--scans",
             "--seed",
             "--sensor",
             "--speed",
             "--origin",
             "--threads",
             "--block",
             "--street",
             "--moving-vehicles",
             "--rawlog",
             "--estimate-elevations",
             "--gnss-noise",
             "--gnss-bias",
             "--gnss-outage",
             "--gnss-outliers",
             "--pcap",
             "--beam-errors",
             "--elevation-bias",
             "--range-noise"},
            {"--identical-blocks", "--motion-distortion", "--gnss-only", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (auto dirs = args.value("--estimate-elevations")) return estimateElevations(*dirs);
  if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const SimOptions o = simOptions(args);
  sim::CityOptions city = o.city;
  const Trajectory poses = routePoses(o, city);
  std::vector<std::size_t> outliers;
  const auto fixes = sim::simulateGnss(poses, o.gnss, &outliers);
  auto writeOutliers = [&] {
    if (o.gnss.outlier_fraction <= 0.0) return;
    std::ofstream f((fs::path(o.out_dir) / "gnss_outliers.txt").string());
    f.precision(17);
    for (const std::size_t i : outliers) f << fixes[i].timestamp_s << "\n";
    if (!f) throw InputError(o.out_dir + "/gnss_outliers.txt", InputError::kNoFrame, "cannot write");
  };
  if (args.flag("--gnss-only")) {
    fs::create_directories(o.out_dir);
    io::writeGnssCsv((fs::path(o.out_dir) / "gnss.csv").string(), fixes);
    writeOutliers();
    std::cout << "suma sim: " << fixes.size() << " GNSS fixes (" << outliers.size() << " multipath) for "
              << poses.size() << " poses in " << o.out_dir << "/gnss.csv\n";
    return 0;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const sim::Scene scene = sim::generateCity(city);
  const sim::MovingVehicles vehicles(city, o.vehicle_count);
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "suma sim: city of " << scene.boxes().size() << " boxes and " << scene.triangles().size()
            << " ground triangles in " << gen_s << " s; " << poses.size() << " scans of " << o.model.name
            << " on route " << o.route;
  if (o.vehicle_count > 0) std::cout << ", " << o.vehicle_count << " moving vehicles";
  if (o.distortion) std::cout << ", motion distortion";
  std::cout << std::endl;

  const sim::KittiDatasetWriter writer(o.out_dir, o.model);
  std::optional<sim::VelodynePcapWriter> pcap;
  if (o.pcap) {
    pcap.emplace(*o.pcap, o.model);
    if (pcap->model() == sim::VelodynePcapWriter::Model::kHdl64) pcap->writeCalibration(*o.pcap + ".db.xml");
  }
  const DriveResult drive = simulateDrive(o, poses, scene, vehicles, writer, fixes, pcap ? &*pcap : nullptr);
  writer.finish(poses, fixes);
  writeOutliers();
  std::cout << "suma sim: " << poses.size() << " scans in " << drive.seconds
            << " s: " << static_cast<double>(poses.size()) / drive.seconds << " scans/s, "
            << drive.points / std::max<std::size_t>(1, poses.size()) << " points per scan, " << o.threads
            << " threads\n  sequence in " << writer.sequenceDir() << "\n";
  if (pcap) {
    std::cout << "  pcap " << *o.pcap << " (" << pcap->dataPackets() << " " << pcap->modelName()
              << " data packets, " << pcap->positionPackets() << " position packets)\n";
    if (pcap->model() == sim::VelodynePcapWriter::Model::kHdl64)
      std::cout << "  calibration " << *o.pcap
                << ".db.xml (suma driver --velodyne-model HDL64 --velodyne-calibration)\n";
  }
  if (o.rawlog) {
    writer.writeRawlog(*o.rawlog, fixes);
    std::cout << "  rawlog " << *o.rawlog << " (" << poses.size() << " scans, " << fixes.size()
              << " GNSS fixes)\n";
  }
  return 0;
}

}  // namespace suma::cli
