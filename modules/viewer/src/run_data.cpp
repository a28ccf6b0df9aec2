#include "suma/viewer/run_data.hpp"

#include <algorithm>
#include <cmath>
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

namespace {

/// The LAS public header's fields the reader needs (LAS 1.2-1.4, little-endian).
struct LasHeader {
  std::uint8_t minor = 0, format = 0;
  std::uint32_t offset_to_points = 0;
  std::uint16_t record = 0;
  std::uint64_t count = 0;
  double scale[3] = {}, offset[3] = {}, max[3] = {}, min[3] = {};
  std::string software;
};

template <class T>
T le(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

LasHeader readLasHeader(std::ifstream& in, const fs::path& path) {
  const auto bad = [&](const std::string& why) {
    return InputError(path.string(), InputError::kNoFrame, why);
  };
  char h[375] = {};
  in.read(h, 227);
  if (in.gcount() < 4 || std::memcmp(h, "LASF", 4) != 0) throw bad("not a LAS file (no LASF signature)");
  if (!in) throw bad("the LAS header is cut short");
  LasHeader l;
  if (h[24] != 1 || h[25] < 2 || h[25] > 4)
    throw bad("LAS version " + std::to_string(h[24]) + "." + std::to_string(h[25]) + " (reads 1.2 to 1.4)");
  l.minor = static_cast<std::uint8_t>(h[25]);
  l.software.assign(h + 58, strnlen(h + 58, 32));
  l.offset_to_points = le<std::uint32_t>(h + 96);
  const auto format = static_cast<std::uint8_t>(h[104]);
  if (format & 0xC0) throw bad("compressed (LAZ): decompress it first (laszip, pdal translate)");
  l.format = format & 0x3F;
  if (l.format > 10) throw bad("point format " + std::to_string(l.format));
  l.record = le<std::uint16_t>(h + 105);
  l.count = le<std::uint32_t>(h + 107);
  for (std::size_t k = 0; k < 3; ++k) {
    l.scale[k] = le<double>(h + 131 + 8 * k);
    l.offset[k] = le<double>(h + 155 + 8 * k);
    l.max[k] = le<double>(h + 179 + 16 * k);
    l.min[k] = le<double>(h + 187 + 16 * k);
  }
  if (l.minor == 4) {
    in.read(h + 227, 375 - 227);
    if (!in) throw bad("the LAS 1.4 header is cut short");
    l.count = le<std::uint64_t>(h + 247);
  }
  if (l.record < 12 || l.offset_to_points < 227) throw bad("a point record or offset too small for LAS");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  if (l.offset_to_points > size || (size - l.offset_to_points) / l.record < l.count)
    throw bad("states " + std::to_string(l.count) + " points, more than the file holds");
  return l;
}

}  // namespace

Eigen::Vector3d lasOrigin(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), InputError::kNoFrame, "cannot open");
  const LasHeader l = readLasHeader(in, path);
  return {std::floor(l.min[0]), std::floor(l.min[1]), std::floor(l.min[2])};
}

MapPoints readLasMap(const fs::path& path, std::size_t max_points, const Eigen::Vector3d& origin) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), InputError::kNoFrame, "cannot open (no map.las in the run?)");
  const LasHeader l = readLasHeader(in, path);
  // suma's own file: format 7 (36 bytes) and its five extra floats (radius, stability, normal ENU).
  const bool suma = l.software.rfind("suma", 0) == 0 && l.format == 7 && l.record == 36 + 20;
  const std::size_t stride =
      max_points == 0 ? 1 : std::max<std::size_t>(1, (l.count + max_points - 1) / max_points);
  MapPoints m;
  m.total = l.count;
  m.xyz.reserve(l.count / stride + 1);
  m.normal.reserve(l.count / stride + 1);
  m.created_scan.reserve(l.count / stride + 1);
  in.seekg(l.offset_to_points);
  // Point source ID: at 18 in formats 0-5, at 20 in 6-10.
  const std::size_t source_at = l.format >= 6 ? 20 : 18;
  std::vector<char> buf(std::size_t{l.record} * 4096);
  std::uint64_t i = 0;
  while (i < l.count) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(4096, l.count - i));
    in.read(buf.data(), static_cast<std::streamsize>(n * l.record));
    if (!in) throw InputError(path.string(), static_cast<std::int64_t>(i), "file ends inside the points");
    for (std::size_t k = 0; k < n; ++k, ++i) {
      if (i % stride != 0) continue;
      const char* r = buf.data() + k * l.record;
      Eigen::Vector3d p;
      for (Eigen::Index a = 0; a < 3; ++a)
        p[a] = le<std::int32_t>(r + 4 * a) * l.scale[a] + l.offset[a] - origin[a];
      m.xyz.push_back(p.cast<float>());
      Eigen::Vector3f nrm = Eigen::Vector3f::UnitZ();
      if (suma) nrm = Eigen::Vector3f(le<float>(r + 44), le<float>(r + 48), le<float>(r + 52));
      m.normal.push_back(nrm);
      m.created_scan.push_back(l.record >= source_at + 2 ? le<std::uint16_t>(r + source_at) : 0u);
    }
  }
  return m;
}

RunData loadRun(const fs::path& dir, std::size_t max_points, MapFile map) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), InputError::kNoFrame, "not a run directory");
  RunData run;
  run.dir = dir;
  if (map == MapFile::Auto)
    map = fs::exists(dir / "map.ply") || !fs::exists(dir / "map.las") ? MapFile::Ply : MapFile::Las;
  if (map == MapFile::Ply) {
    run.map_file = "map.ply";
    run.map = readSurfelPly(dir / "map.ply", max_points);
    const fs::path poses = dir / "poses_kitti.txt";
    if (!fs::exists(poses))
      throw InputError(poses.string(), InputError::kNoFrame, "missing (not a suma run?)");
    run.trajectory = positions(io::readKittiPoses(poses.string()));
  } else {
    run.map_file = "map.las";
    const fs::path poses = dir / "poses_utm_tum.txt";
    if (!fs::exists(poses))
      throw InputError(poses.string(), InputError::kNoFrame,
                       "missing: map.las needs the run's UTM poses (a georeferenced run)");
    run.origin = lasOrigin(dir / "map.las");
    run.map = readLasMap(dir / "map.las", max_points, run.origin);
    for (const Eigen::Vector3d& p : positions(io::readTumTrajectory(poses.string())))
      run.trajectory.push_back(p - run.origin);
    std::ostringstream f;
    f.precision(12);
    f << "UTM less (" << run.origin.x() << ", " << run.origin.y() << ", " << run.origin.z() << ")";
    run.frame = f.str();
  }
  loadGroundTruth(run);
  if (fs::exists(dir / "report.json")) run.loops = parseLoopEvents(readText(dir / "report.json"));
  run.status = readStatus(dir / "stats.csv");
  return run;
}

}  // namespace suma::viewer
