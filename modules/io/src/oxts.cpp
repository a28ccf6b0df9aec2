#include "oxts.hpp"

#include <cmath>
#include <filesystem>

#include "kitti_common.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/units.hpp"

namespace suma::io::detail {

namespace {

namespace fs = std::filesystem;
constexpr double kEarthRadius_m = 6378137.0;  // KITTI raw devkit

Eigen::Matrix3d oxtsRotation(const OxtsRecord& r) {
  return (Eigen::AngleAxisd(r.yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(r.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// The KITTI raw devkit's pose convention (convertOxtsToPose.m, latToScale / latlonToMercator): a
/// spherical Mercator projection scaled by cos(latitude of the first record). It is the dataset's
/// convention, not a geodetic conversion (it differs from true local ENU by ~0.6 m over 500 m), and
/// stays here so that the ground truth matches the devkit's; geodesy proper is the geo module's.
Eigen::Vector3d kittiDevkitMercator(const OxtsRecord& r, double scale) {
  return {scale * kEarthRadius_m * deg2rad(r.lon_deg),
          scale * kEarthRadius_m * std::log(std::tan((90.0 + r.lat_deg) * M_PI / 360.0)), r.alt_m};
}

}  // namespace

std::vector<OxtsRecord> readOxts(const std::string& oxts_dir) {
  const std::string times_path = (fs::path(oxts_dir) / "timestamps.txt").string();
  const auto times = readLines(times_path, "OXTS timestamps");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(oxts_dir) / "data")) {
    if (e.path().extension() == ".txt") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.size() != times.size()) {
    throw InputError(times_path, InputError::kNoFrame,
                     std::to_string(times.size()) + " OXTS timestamps for " + std::to_string(files.size()) +
                         " files in oxts/data");
  }
  std::vector<OxtsRecord> out;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto lines = readLines(files[i], "OXTS record");
    if (lines.empty()) throw InputError(files[i], static_cast<std::int64_t>(i), "empty OXTS record");
    const auto v = parseNumbers(lines[0], files[i], 0, static_cast<std::int64_t>(i));
    if (v.size() != 30) {
      throw InputError(files[i], static_cast<std::int64_t>(i),
                       std::to_string(v.size()) + " values, an OXTS record has 30 (oxts/dataformat.txt)");
    }
    OxtsRecord r;
    r.timestamp_s = parseKittiRawTime(times[i], times_path, i);
    r.lat_deg = v[0];
    r.lon_deg = v[1];
    r.alt_m = v[2];
    r.roll_rad = v[3];
    r.pitch_rad = v[4];
    r.yaw_rad = v[5];
    r.vn = v[6];
    r.ve = v[7];
    r.vu = v[10];
    r.pos_accuracy_m = v[23];
    r.num_sats = static_cast<int>(v[26]);
    r.pos_mode = static_cast<int>(v[27]);
    out.push_back(r);
  }
  return out;
}

std::vector<Eigen::Isometry3d> oxtsGpsPoses(const std::vector<OxtsRecord>& r) {
  std::vector<Eigen::Isometry3d> out;
  if (r.empty()) return out;
  const double scale = std::cos(deg2rad(r.front().lat_deg));
  for (const OxtsRecord& x : r) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = oxtsRotation(x);
    T.translation() = kittiDevkitMercator(x, scale);
    out.push_back(T);
  }
  return out;
}

std::vector<Eigen::Isometry3d> oxtsInsPoses(const std::vector<OxtsRecord>& r) {
  std::vector<Eigen::Isometry3d> out;
  if (r.empty()) return out;
  Eigen::Vector3d p = kittiDevkitMercator(r.front(), std::cos(deg2rad(r.front().lat_deg)));
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (i > 0) {
      const double dt = r[i].timestamp_s - r[i - 1].timestamp_s;
      const Eigen::Vector3d v0(r[i - 1].ve, r[i - 1].vn, r[i - 1].vu), v1(r[i].ve, r[i].vn, r[i].vu);
      p += 0.5 * (v0 + v1) * dt;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = oxtsRotation(r[i]);
    T.translation() = p;
    out.push_back(T);
  }
  return out;
}

GnssFix toGnssFix(const OxtsRecord& r) {
  GnssFix f;
  f.timestamp_s = r.timestamp_s;
  f.latitude_deg = r.lat_deg;
  f.longitude_deg = r.lon_deg;
  f.altitude_m = r.alt_m;
  f.horizontal_accuracy_m = r.pos_accuracy_m;
  f.num_satellites = r.num_sats;
  f.fix_mode = r.pos_mode;
  // OXTS position modes (RT3000 manual; KITTI oxts/dataformat.txt "posmode") on the GGA scale:
  // 0 none, 3 SPS, 4 differential, 5 RTK float, 6 RTK integer; others (search, Doppler, ...) unknown.
  switch (r.pos_mode) {
    case 0:
      f.quality = gnss_quality::kInvalid;
      break;
    case 3:
      f.quality = gnss_quality::kGps;
      break;
    case 4:
      f.quality = gnss_quality::kDgps;
      break;
    case 5:
      f.quality = gnss_quality::kRtkFloat;
      break;
    case 6:
      f.quality = gnss_quality::kRtkFixed;
      break;
    default:
      f.quality = gnss_quality::kUnknown;
      break;
  }
  f.roll_rad = r.roll_rad;
  f.pitch_rad = r.pitch_rad;
  return f;
}

}  // namespace suma::io::detail
