// KITTI odometry layout and GNSS fixes for simulated drives.
#include "suma/sim/dataset_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>

#include "suma/core/errors.hpp"
#include "suma/core/units.hpp"
#include "suma/geo/geodesy.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/io/rawlog_writer.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/sim/routes.hpp"

namespace suma::sim {

namespace {

namespace fs = std::filesystem;

std::ofstream openOut(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, InputError::kNoFrame, "cannot write (check the directory and permissions)");
  f << std::setprecision(17);
  return f;
}

void writeMatrixLine(std::ofstream& f, const std::string& key, const double (&v)[12]) {
  f << key << ":";
  for (double x : v) f << " " << x;
  f << "\n";
}

/// The written KITTI sequence with the simulated GNSS fixes (KITTI odometry sequences have none).
class SequenceWithGnss : public io::ScanSource {
 public:
  SequenceWithGnss(std::unique_ptr<io::ScanSource> seq, std::vector<GnssFix> gnss)
      : seq_(std::move(seq)), gnss_(std::move(gnss)) {}
  std::size_t size() const override { return seq_->size(); }
  Scan read(std::size_t i) const override { return seq_->read(i); }
  double timestamp(std::size_t i) const override { return seq_->timestamp(i); }
  std::string sensorLabel() const override { return seq_->sensorLabel(); }
  std::string describe() const override { return seq_->describe() + " with simulated GNSS"; }
  std::vector<GnssFix> gnss() const override { return gnss_; }

 private:
  std::unique_ptr<io::ScanSource> seq_;
  std::vector<GnssFix> gnss_;
};

}  // namespace

void KittiDatasetWriter::writeRawlog(const std::string& path, const std::vector<GnssFix>& gnss,
                                     const std::function<void(std::size_t, std::size_t)>& progress) const {
  const SequenceWithGnss src(io::openSource(seq_dir_), gnss);
  io::writeRawlog(src, path, {}, progress);
}

std::vector<GnssFix> simulateGnss(const Trajectory& poses, const GnssOptions& o,
                                  std::vector<std::size_t>* outliers) {
  std::vector<GnssFix> out;
  if (poses.empty()) return out;
  std::mt19937_64 rng(o.seed ^ 0x6A5D39EAE116586Dull);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double t_begin = poses.front().timestamp_s, t_end = poses.back().timestamp_s;
  const double span = t_end - t_begin;
  double out0 = 0.0, out1 = -1.0;  // outage interval
  if (o.outage_s > 0.0 && span > 3.0 * o.outage_s) {
    out0 = t_begin + span / 3.0 + uni(rng) * (span / 3.0 - o.outage_s);
    out1 = out0 + o.outage_s;
  }
  const geo::LocalFrame frame({o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m});
  Eigen::Vector3d bias(gauss(rng), gauss(rng), gauss(rng));
  bias *= o.bias_sigma_m;
  double t_prev = t_begin;
  for (const auto& p : poses) {
    const double phi_gm = std::exp(-(p.timestamp_s - t_prev) / 60.0);
    t_prev = p.timestamp_s;
    for (int k = 0; k < 3; ++k)
      bias[k] = phi_gm * bias[k] + std::sqrt(1.0 - phi_gm * phi_gm) * o.bias_sigma_m * gauss(rng);
    const Eigen::Vector3d noise(gauss(rng), gauss(rng), 1.5 * gauss(rng));
    const bool dropped = uni(rng) < o.drop;
    if (dropped || (p.timestamp_s >= out0 && p.timestamp_s < out1)) continue;
    Eigen::Vector3d enu = p.T_world_sensor.translation() + bias + o.white_sigma_m * noise;
    if (o.outlier_fraction > 0.0 && uni(rng) < o.outlier_fraction) {
      const double r = o.outlier_min_m + (o.outlier_max_m - o.outlier_min_m) * uni(rng);
      const double a = 2.0 * kPi * uni(rng);
      enu += Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
      if (outliers) outliers->push_back(out.size());
    }
    GnssFix f;
    f.timestamp_s = p.timestamp_s;
    const geo::Geodetic g = frame.toWgs84(enu);
    f.latitude_deg = g.latitude_deg;
    f.longitude_deg = g.longitude_deg;
    f.altitude_m = g.altitude_m;
    f.horizontal_accuracy_m = std::hypot(o.white_sigma_m, o.bias_sigma_m);
    f.vertical_accuracy_m = 1.5 * f.horizontal_accuracy_m;
    f.quality = gnss_quality::kSimulation;
    out.push_back(f);
  }
  return out;
}

KittiDatasetWriter::KittiDatasetWriter(const std::string& out_dir, const LidarModel& model,
                                       const std::string& sequence)
    : out_dir_(out_dir),
      seq_dir_((fs::path(out_dir) / "sequences" / sequence).string()),
      sequence_(sequence) {
  std::error_code ec;
  fs::create_directories(fs::path(seq_dir_) / "velodyne", ec);
  fs::create_directories(fs::path(out_dir) / "poses", ec);
  if (ec)
    throw InputError(out_dir, InputError::kNoFrame, "cannot create the output directories: " + ec.message());
  for (const auto& e : fs::directory_iterator(fs::path(seq_dir_) / "velodyne")) {  // a fresh sequence
    if (e.path().extension() == ".bin") fs::remove(e.path());
  }
  auto f = openOut((fs::path(seq_dir_) / "sensor.txt").string());
  char offset[64];
  std::snprintf(offset, sizeof(offset), "%.9g", model.elevation_bias_deg);
  f << "# suma sim: the simulated sensor, and how far above the points placed here its beams were\n"
       "# cast (degrees, every beam); suma's KITTI reader raises the points by it (decision 116)\n"
    << "sensor: " << model.name << "\nelevation_offset_deg: " << offset << "\n";
}

void KittiDatasetWriter::writeScan(std::size_t i, const Scan& scan) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.bin", i);
  io::writeKittiBin((fs::path(seq_dir_) / "velodyne" / name).string(), scan);
}

void KittiDatasetWriter::finish(const Trajectory& poses, const std::vector<GnssFix>& gnss) const {
  if (poses.empty()) throw ConfigError("no poses to write");
  {
    auto f = openOut((fs::path(seq_dir_) / "times.txt").string());
    f << std::scientific << std::setprecision(6);
    for (const auto& p : poses) f << p.timestamp_s << "\n";
  }
  {
    auto f = openOut((fs::path(seq_dir_) / "calib.txt").string());
    // Camera matrices of KITTI sequence 00 (no images are simulated; kept for tools that parse them).
    const double P0[12] = {718.856, 0, 607.1928, 0, 0, 718.856, 185.2157, 0, 0, 0, 1, 0};
    const double P1[12] = {718.856, 0, 607.1928, -386.1448, 0, 718.856, 185.2157, 0, 0, 0, 1, 0};
    const double P2[12] = {718.856,  0,          607.1928, 45.38225, 0, 718.856,
                           185.2157, -0.1130887, 0,        0,        1, 0.003779761};
    const double P3[12] = {718.856,  0,        607.1928, -337.2877, 0, 718.856,
                           185.2157, 2.369057, 0,        0,         1, 0.004915215};
    writeMatrixLine(f, "P0", P0);
    writeMatrixLine(f, "P1", P1);
    writeMatrixLine(f, "P2", P2);
    writeMatrixLine(f, "P3", P3);
    const Eigen::Isometry3d Tr = simTrVeloToCam0();
    double tr[12];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) tr[4 * r + c] = Tr.linear()(r, c);
      tr[4 * r + 3] = Tr.translation()[r];
    }
    writeMatrixLine(f, "Tr", tr);
  }
  // Ground truth as KITTI ships it: cam0 poses relative to the first one.
  const Eigen::Isometry3d T0_inv = poses.front().T_world_sensor.inverse();
  Trajectory relative = poses;
  for (auto& p : relative) p.T_world_sensor = T0_inv * p.T_world_sensor;
  io::KittiWriteOptions wo;
  wo.T_cam0_velo = simTrVeloToCam0();
  io::writeKittiPoses((fs::path(out_dir_) / "poses" / (sequence_ + ".txt")).string(), relative, wo);
  io::writeKittiPoses((fs::path(out_dir_) / "poses_world_velodyne.txt").string(), poses);
  io::writeGnssCsv((fs::path(out_dir_) / "gnss.csv").string(), gnss);
}

}  // namespace suma::sim
