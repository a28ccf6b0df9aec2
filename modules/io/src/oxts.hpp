#pragma once
// OXTS RT3003 GPS/INS records of KITTI raw drives and the two ground-truth references built from
// them (data README, KITTI raw devkit convention). Internal to io.
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/gnss.hpp"

namespace suma::io::detail {

struct OxtsRecord {
  double timestamp_s = 0.0;
  double lat_deg = 0.0, lon_deg = 0.0, alt_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double vn = 0.0, ve = 0.0, vu = 0.0;  // m/s north, east, up
  double pos_accuracy_m = 0.0;
  int num_sats = -1;
  int pos_mode = -1;
};

/// oxts/data/*.txt (30 values per line) with oxts/timestamps.txt; throws InputError naming the file.
std::vector<OxtsRecord> readOxts(const std::string& oxts_dir);

/// T_world_imu by the KITTI raw devkit convention (its Mercator with scale cos(lat0), not geodetic ENU),
/// R = Rz(yaw) Ry(pitch) Rx(roll).
std::vector<Eigen::Isometry3d> oxtsGpsPoses(const std::vector<OxtsRecord>& r);

/// T_world_imu with the same orientation and positions from integrating (ve, vn, vu) over the
/// OXTS timestamps (trapezoidal rule), starting at the first GPS position.
std::vector<Eigen::Isometry3d> oxtsInsPoses(const std::vector<OxtsRecord>& r);

GnssFix toGnssFix(const OxtsRecord& r);

}  // namespace suma::io::detail
