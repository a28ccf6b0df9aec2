// KITTI odometry layout: sequences/XX/{velodyne/*.bin, times.txt, calib.txt}, poses/XX.txt.
#include <filesystem>

#include "kitti_common.hpp"
#include "sources.hpp"
#include "suma/core/errors.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/kitti_bin.hpp"

namespace suma::io::detail {

namespace {

namespace fs = std::filesystem;

class KittiOdometrySource : public KittiScanSource {
 public:
  KittiOdometrySource(const std::string& dir, const SourceOptions& options);

  std::string describe() const override {
    return "KITTI odometry sequence " + dir_ + " (" + std::to_string(files_.size()) + " scans" +
           (gt_.empty() ? ", no ground truth" : ", ground truth " + gt_file_) +
           (gnss_.fixes.empty() ? ")" : ", " + std::to_string(gnss_.fixes.size()) + " GNSS fixes)");
  }
  std::vector<GroundTruth> groundTruth() const override { return gt_; }
  std::optional<Eigen::Isometry3d> T_cam0_velo() const override { return Tr_; }
  std::vector<GnssFix> gnss() const override { return gnss_.fixes; }
  std::optional<Eigen::Isometry3d> T_sensor_gnss() const override { return gnss_.T_sensor_gnss; }

 private:
  void loadPoses(const std::string& path);

  std::string dir_;
  Eigen::Isometry3d Tr_ = Eigen::Isometry3d::Identity();
  std::vector<GroundTruth> gt_;
  std::string gt_file_;
  GnssCsv gnss_;  ///< a simulated drive's gnss.csv (KITTI's own sequences have none)
};

KittiOdometrySource::KittiOdometrySource(const std::string& dir, const SourceOptions& options)
    : KittiScanSource(options), dir_(dir) {
  files_ = listKittiBins((fs::path(dir) / "velodyne").string());
  if (files_.empty()) throw InputError(dir + "/velodyne", InputError::kNoFrame, "no .bin scans");
  readSensorFile(dir);

  const std::string times_path = (fs::path(dir) / "times.txt").string();
  const auto lines = readLines(times_path, "times.txt (one time in seconds per scan)");
  if (lines.size() != files_.size()) {
    throw InputError(times_path, InputError::kNoFrame,
                     std::to_string(lines.size()) + " timestamps for " + std::to_string(files_.size()) +
                         " scans in velodyne/: they must match one to one");
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto v = parseNumbers(lines[i], times_path, i, static_cast<std::int64_t>(i));
    if (v.size() != 1)
      throw InputError(times_path, static_cast<std::int64_t>(i), "expected one number per line");
    times_.push_back(v[0]);
  }
  checkMonotonic(times_, times_path);

  const std::string calib = (fs::path(dir) / "calib.txt").string();
  if (!fs::exists(calib)) {
    throw InputError(calib, InputError::kNoFrame,
                     "missing calibration file: KITTI odometry sequences need calib.txt with the 'Tr:' line "
                     "(velodyne -> cam0)");
  }
  Tr_ = isometryFrom3x4(calibValues(calib, "Tr", 12), calib, 0);

  std::string poses = options.kitti_poses_file;
  if (poses.empty()) {
    const fs::path seq = fs::path(dir).lexically_normal();
    const std::string name =
        seq.has_filename() ? seq.filename().string() : seq.parent_path().filename().string();
    const fs::path candidate = seq.parent_path().parent_path() / "poses" / (name + ".txt");
    if (fs::exists(candidate)) poses = candidate.string();
  } else if (!fs::exists(poses)) {
    throw InputError(poses, InputError::kNoFrame, "ground-truth pose file not found");
  }
  if (!poses.empty()) loadPoses(poses);
  // suma sim writes OUT/gnss.csv beside OUT/sequences/SEQ.
  fs::path seq = fs::path(dir).lexically_normal();
  if (!seq.has_filename()) seq = seq.parent_path();
  const fs::path gnss = seq.parent_path().parent_path() / "gnss.csv";
  if (seq.parent_path().filename() == "sequences" && fs::exists(gnss)) gnss_ = readGnssCsv(gnss.string());
}

void KittiOdometrySource::loadPoses(const std::string& path) {
  const auto lines = readLines(path, "ground-truth poses (KITTI 3x4)");
  if (lines.size() != files_.size()) {
    throw InputError(path, InputError::kNoFrame,
                     std::to_string(lines.size()) + " poses for " + std::to_string(files_.size()) +
                         " scans: a KITTI pose file has one line per scan");
  }
  GroundTruth gt{
      "kitti_poses", "KITTI odometry ground truth (" + path + "), moved to the velodyne frame", {}};
  const Eigen::Isometry3d Tr_inv = Tr_.inverse();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto v = parseNumbers(lines[i], path, i, static_cast<std::int64_t>(i));
    if (v.size() != 12) {
      throw InputError(
          path, static_cast<std::int64_t>(i),
          "line " + std::to_string(i + 1) + " has " + std::to_string(v.size()) + " values, expected 12");
    }
    // Poses are of cam0 in the first cam0 frame: P_velo = Tr^-1 P_cam Tr.
    gt.poses.push_back({times_[i], Tr_inv * isometryFrom3x4(v, path, i) * Tr_});
  }
  gt_.push_back(std::move(gt));
  gt_file_ = path;
}

}  // namespace

std::unique_ptr<ScanSource> openKittiOdometry(const std::string& dir, const SourceOptions& options) {
  return std::make_unique<KittiOdometrySource>(dir, options);
}

}  // namespace suma::io::detail
