#include "suma/viewer/run_data.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include "suma/core/errors.hpp"
#include "suma/eval/alignment.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::viewer {

namespace fs = std::filesystem;

namespace {

std::vector<Eigen::Vector3d> positions(const Trajectory& t) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(t.size());
  for (const auto& s : t) p.push_back(s.T_world_sensor.translation());
  return p;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), InputError::kNoFrame, "cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The ground truth `suma run` wrote beside the poses, aligned onto the estimate (SE(3) over the
/// common scans) so that both lines lie on the map.
void loadGroundTruth(RunData& run) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run.dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("ground_truth_", 0) == 0 && e.path().extension() == ".txt") files.push_back(e.path());
  }
  if (files.empty()) return;
  std::sort(files.begin(), files.end());
  const std::vector<Eigen::Vector3d> gt = positions(io::readKittiPoses(files.front().string()));
  const std::size_t n = std::min(gt.size(), run.trajectory.size());
  if (n == 0) return;
  const std::vector<Eigen::Vector3d> src(gt.begin(), gt.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<Eigen::Vector3d> dst(run.trajectory.begin(),
                                         run.trajectory.begin() + static_cast<std::ptrdiff_t>(n));
  const eval::Similarity T = eval::alignPoints(src, dst, eval::Alignment::kSe3);
  for (const auto& p : src) run.ground_truth.push_back(T.apply(p));
  const std::string stem = files.front().stem().string();
  run.ground_truth_name = stem.substr(std::strlen("ground_truth_"));
}

std::vector<ScanStatus> readStatus(const fs::path& path) {
  std::vector<ScanStatus> status;
  std::ifstream in(path);
  if (!in) return status;
  std::string line;
  std::getline(in, line);  // header: scan,timestamp_s,status,...
  while (std::getline(in, line)) {
    const std::size_t a = line.find(',');
    const std::size_t b = a == std::string::npos ? a : line.find(',', a + 1);
    const std::size_t c = b == std::string::npos ? b : line.find(',', b + 1);
    if (c == std::string::npos)
      throw InputError(path.string(), static_cast<std::int64_t>(status.size()),
                       "expected scan,timestamp_s,status,...");
    status.push_back(parseScanStatus(line.substr(b + 1, c - b - 1)));
  }
  return status;
}

}  // namespace

ScanStatus parseScanStatus(const std::string& name) {
  if (name == "tracking" || name == "initialized") return ScanStatus::Tracking;
  if (name == "degenerate") return ScanStatus::Degenerate;
  if (name == "frame_to_frame") return ScanStatus::FrameToFrame;
  if (name == "lost") return ScanStatus::Lost;
  return ScanStatus::Other;
}

MapPoints readSurfelPly(const fs::path& path, std::size_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), InputError::kNoFrame, "cannot open (no map.ply in the run?)");
  std::string line, header;
  std::size_t count = 0;
  bool binary = false;
  while (std::getline(in, line)) {
    if (line.rfind("format binary_little_endian", 0) == 0) binary = true;
    if (line.rfind("element vertex ", 0) == 0) count = std::stoull(line.substr(15));
    if (line.rfind("property ", 0) == 0) header += line.substr(9) + ";";
    if (line == "end_header") break;
  }
  const char* kLayout =
      "float x;float y;float z;float nx;float ny;float nz;float radius;float stability;uint created_scan;"
      "uint updated_scan;";
  if (!binary || header != kLayout || !in)
    throw InputError(path.string(), InputError::kNoFrame, "not a suma surfel PLY (pipeline/map_export)");
  constexpr std::size_t kRecord = 40;
  const std::size_t stride =
      max_points == 0 ? 1 : std::max<std::size_t>(1, (count + max_points - 1) / max_points);
  MapPoints m;
  m.total = count;
  m.xyz.reserve(count / stride + 1);
  m.normal.reserve(count / stride + 1);
  m.created_scan.reserve(count / stride + 1);
  std::vector<char> buf(kRecord * 4096);
  std::size_t i = 0;
  while (i < count) {
    const std::size_t n = std::min<std::size_t>(4096, count - i);
    in.read(buf.data(), static_cast<std::streamsize>(n * kRecord));
    if (!in) throw InputError(path.string(), static_cast<std::int64_t>(i), "file ends inside the vertices");
    for (std::size_t k = 0; k < n; ++k, ++i) {
      if (i % stride != 0) continue;
      float f[8];
      std::uint32_t created = 0;
      std::memcpy(f, buf.data() + k * kRecord, sizeof f);
      std::memcpy(&created, buf.data() + k * kRecord + 32, sizeof created);
      m.xyz.emplace_back(f[0], f[1], f[2]);
      m.normal.emplace_back(f[3], f[4], f[5]);
      m.created_scan.push_back(created);
    }
  }
  return m;
}

std::vector<LoopMark> parseLoopEvents(const std::string& report) {
  std::vector<LoopMark> loops;
  const std::size_t events = report.find("\"events\"");
  if (events == std::string::npos) return loops;
  for (std::size_t at = report.find("{\"scan\": ", events); at != std::string::npos;
       at = report.find("{\"scan\": ", at + 1)) {
    LoopMark m;
    const std::size_t cand = report.find("\"candidate\": ", at);
    const std::size_t dec = report.find("\"decision\": \"", at);
    if (cand == std::string::npos || dec == std::string::npos) break;
    m.scan = std::stoull(report.substr(at + 9, 20));
    m.candidate = std::stoull(report.substr(cand + 13, 20));
    m.confirmed = report.compare(dec + 13, 9, "confirmed") == 0;
    if (report.compare(dec + 13, 10, "hypothesis") == 0) continue;  // still open at its time
    loops.push_back(m);
  }
  return loops;
}

RunData loadRun(const fs::path& dir, std::size_t max_points) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), InputError::kNoFrame, "not a run directory");
  RunData run;
  run.dir = dir;
  run.map = readSurfelPly(dir / "map.ply", max_points);
  const fs::path poses = dir / "poses_kitti.txt";
  if (!fs::exists(poses)) throw InputError(poses.string(), InputError::kNoFrame, "missing (not a suma run?)");
  run.trajectory = positions(io::readKittiPoses(poses.string()));
  loadGroundTruth(run);
  if (fs::exists(dir / "report.json")) run.loops = parseLoopEvents(readText(dir / "report.json"));
  run.status = readStatus(dir / "stats.csv");
  return run;
}

}  // namespace suma::viewer
