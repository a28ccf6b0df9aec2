// KITTI raw layout: DATE/DATE_drive_XXXX_sync/{velodyne_points, oxts} with the date's calib files
// one level up. OXTS gives GNSS fixes and two ground-truth references (data README).
#include <filesystem>

#include "kitti_common.hpp"
#include "oxts.hpp"
#include "sources.hpp"
#include "suma/core/errors.hpp"
#include "suma/io/kitti_bin.hpp"

namespace suma::io::detail {

namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d calibRT(const std::string& path) {
  const auto R = calibValues(path, "R", 9);
  const auto T = calibValues(path, "T", 3);
  return isometryFrom3x4({R[0], R[1], R[2], T[0], R[3], R[4], R[5], T[1], R[6], R[7], R[8], T[2]}, path, 0);
}

std::string requireCalib(const fs::path& dir, const char* name, const char* why) {
  const fs::path p = dir / name;
  if (!fs::exists(p)) {
    throw InputError(p.string(), InputError::kNoFrame,
                     std::string("missing calibration file (") + why +
                         "); KITTI raw keeps the date's calib_*.txt one level above the drive directory");
  }
  return p.string();
}

class KittiRawSource : public KittiScanSource {
 public:
  KittiRawSource(const std::string& dir, const SourceOptions& options);

  std::string describe() const override {
    return "KITTI raw drive " + dir_ + " (" + std::to_string(files_.size()) + " scans, " +
           (gnss_.empty() ? "no OXTS" : std::to_string(gnss_.size()) + " OXTS records") + ")";
  }
  std::vector<GroundTruth> groundTruth() const override { return gt_; }
  std::vector<GnssFix> gnss() const override { return gnss_; }
  std::optional<Eigen::Isometry3d> T_cam0_velo() const override { return T_cam0_velo_; }
  std::optional<Eigen::Isometry3d> T_sensor_gnss() const override { return T_velo_imu_; }

 private:
  void loadOxts(const fs::path& oxts_dir, const fs::path& date_dir);

  std::string dir_;
  std::vector<GroundTruth> gt_;
  std::vector<GnssFix> gnss_;
  std::optional<Eigen::Isometry3d> T_cam0_velo_;
  std::optional<Eigen::Isometry3d> T_velo_imu_;
};

KittiRawSource::KittiRawSource(const std::string& dir, const SourceOptions& options)
    : KittiScanSource(options), dir_(dir) {
  const fs::path drive = fs::path(dir).lexically_normal();
  const fs::path velo = drive / "velodyne_points";
  files_ = listKittiBins((velo / "data").string());
  if (files_.empty()) throw InputError((velo / "data").string(), InputError::kNoFrame, "no .bin scans");
  const std::string times_path = (velo / "timestamps.txt").string();
  const auto lines = readLines(times_path, "velodyne timestamps");
  if (lines.size() != files_.size()) {
    throw InputError(times_path, InputError::kNoFrame,
                     std::to_string(lines.size()) + " timestamps for " + std::to_string(files_.size()) +
                         " scans in velodyne_points/data: they must match one to one");
  }
  for (std::size_t i = 0; i < lines.size(); ++i) times_.push_back(parseKittiRawTime(lines[i], times_path, i));
  checkMonotonic(times_, times_path);

  const fs::path date_dir = (drive.has_filename() ? drive : drive.parent_path()).parent_path();
  // Tr in the odometry benchmark's sense: velodyne -> rectified cam0 (R_rect_00 * T_cam0_velo).
  const std::string v2c = requireCalib(date_dir, "calib_velo_to_cam.txt", "velodyne -> cam0");
  Eigen::Isometry3d T = calibRT(v2c);
  const fs::path c2c = date_dir / "calib_cam_to_cam.txt";
  if (fs::exists(c2c)) {
    const auto r = calibValues(c2c.string(), "R_rect_00", 9);
    Eigen::Isometry3d R_rect =
        isometryFrom3x4({r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0}, c2c.string(), 0);
    T = R_rect * T;
  }
  T_cam0_velo_ = T;

  const fs::path oxts = drive / "oxts";
  if (fs::is_directory(oxts / "data")) loadOxts(oxts, date_dir);
}

void KittiRawSource::loadOxts(const fs::path& oxts_dir, const fs::path& date_dir) {
  const auto records = readOxts(oxts_dir.string());
  if (records.size() != files_.size()) {
    throw InputError((oxts_dir / "data").string(), InputError::kNoFrame,
                     std::to_string(records.size()) + " OXTS records for " + std::to_string(files_.size()) +
                         " scans: a synced drive has one per scan");
  }
  for (const OxtsRecord& r : records) gnss_.push_back(toGnssFix(r));
  const std::string i2v =
      requireCalib(date_dir, "calib_imu_to_velo.txt", "IMU -> velodyne, for ground truth");
  T_velo_imu_ = calibRT(i2v);  // calib_imu_to_velo maps IMU points into the velodyne frame
  const Eigen::Isometry3d T_imu_velo = T_velo_imu_->inverse();

  auto toVelodyne = [&](const std::vector<Eigen::Isometry3d>& T_w_imu) {
    Trajectory out;
    const Eigen::Isometry3d first_inv = (T_w_imu.front() * T_imu_velo).inverse();
    for (std::size_t i = 0; i < T_w_imu.size(); ++i) {
      out.push_back({times_[i], first_inv * T_w_imu[i] * T_imu_velo});  // first scan at identity
    }
    return out;
  };
  gt_.push_back({"oxts_gps", "OXTS GPS/INS poses (KITTI raw convention), velodyne frame",
                 toVelodyne(oxtsGpsPoses(records))});
  gt_.push_back({"oxts_ins", "OXTS orientation with INS velocities integrated over the OXTS timestamps",
                 toVelodyne(oxtsInsPoses(records))});
}

}  // namespace

std::unique_ptr<ScanSource> openKittiRaw(const std::string& dir, const SourceOptions& options) {
  return std::make_unique<KittiRawSource>(dir, options);
}

}  // namespace suma::io::detail
