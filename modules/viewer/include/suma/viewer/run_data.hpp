#pragma once
// A finished run directory as the viewer draws it: the map (map.ply), the trajectory, ground truth
// (aligned onto the trajectory), loop decisions (report.json) and per-scan status (stats.csv).
// No MRPT here: this header is cheap to include.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace suma::viewer {

/// The surfels of map.ply, every `stride`-th one when the map is larger than the limit.
struct MapPoints {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<Eigen::Vector3f> normal;
  std::vector<std::uint32_t> created_scan;
  std::size_t total = 0;  ///< surfels in the file (before decimation)
};

/// One loop-closure decision of report.json: the scan, the old scan it was matched to.
struct LoopMark {
  std::size_t scan = 0, candidate = 0;
  bool confirmed = false;
};

/// stats.csv's status per scan (the pipeline's TrackingStatus names).
enum class ScanStatus { Tracking, Degenerate, FrameToFrame, Lost, Other };
ScanStatus parseScanStatus(const std::string& name);

/// Which map of a run the viewer shows: map.ply (the surfels in the map frame, with the poses of
/// poses_kitti.txt), map.las (in UTM, with the poses of poses_utm_tum.txt: a georeferenced run, or one
/// exported with `suma export`), or map.ply where the run has one, else map.las.
enum class MapFile { Auto, Ply, Las };

struct RunData {
  std::filesystem::path dir;
  MapPoints map;
  std::string map_file;  ///< "map.ply" or "map.las"
  /// map.las: the frame is UTM less this point (a metre-rounded corner of the LAS bounds: floats
  /// keep millimetres there); zero for map.ply. `frame` says which, for the overlay and the log.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::string frame = "map";
  std::vector<Eigen::Vector3d> trajectory;    ///< poses_kitti.txt positions (map frame)
  std::vector<Eigen::Vector3d> ground_truth;  ///< the first ground_truth_*.txt, SE(3)-aligned; may be empty
  std::string ground_truth_name;
  std::vector<LoopMark> loops;
  std::vector<ScanStatus> status;             ///< per scan; empty without stats.csv
  std::vector<Eigen::Vector3f> current_scan;  ///< live: the newest scan's streamed points; empty offline
};

/// Reads `dir`. The map (map.ply or map.las, see MapFile) and its poses (poses_kitti.txt with
/// map.ply, poses_utm_tum.txt with map.las) are required (InputError naming the file otherwise); ground
/// truth, report.json and stats.csv are optional. At most `max_points` map points are kept.
RunData loadRun(const std::filesystem::path& dir, std::size_t max_points = 2'000'000,
                MapFile map = MapFile::Auto);

/// A LAS 1.2-1.4 file's points (point formats 0-10, uncompressed), every k-th so that at most
/// max_points are kept, less `origin`; normals from suma's extra bytes where the file is suma's
/// (generating software "suma ...", point format 7 with its five extra floats), else up; the
/// created scan from the point source ID (suma writes the scan modulo 65536). InputError naming the
/// file for anything else (LAZ, a truncated file, a count the file cannot hold).
MapPoints readLasMap(const std::filesystem::path& path, std::size_t max_points,
                     const Eigen::Vector3d& origin);
/// A metre-rounded corner (minimum x, y, z) of a LAS file's bounds, from its header.
Eigen::Vector3d lasOrigin(const std::filesystem::path& path);

/// map.ply as suma writes it (binary little endian, pipeline/map_export.cpp); InputError otherwise.
MapPoints readSurfelPly(const std::filesystem::path& path, std::size_t max_points);

/// The loop events of a report.json text ("scan", "candidate", "decision" of each event).
std::vector<LoopMark> parseLoopEvents(const std::string& report_json);

}  // namespace suma::viewer
