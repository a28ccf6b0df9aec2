#pragma once
// What a Velodyne puts on the wire, for simulated sweeps: a pcap capture (classic format, Ethernet /
// IPv4 / UDP from 192.168.1.201) of its 1206-byte data packets to port 2368 and 554-byte position
// packets with a $GPRMC sentence to port 8308. Two models, chosen by the simulated sensor:
//
// VLP-16 (--sensor vlp16), the VLP-16 user manual's layout: 12 blocks of 0xFFEE, an azimuth in
// 0.01 deg and 2 firing sequences x 16 lasers of (distance in 2 mm units, reflectivity); then the
// timestamp (microseconds past the hour), the return mode (0x37 strongest) and the product id (0x22
// VLP-16). Laser ids are the sensor's interleaved order (id 2k: -15 + 2k deg, id 2k+1: 1 + 2k deg).
// The sweep's columns map one to one onto firing sequences (1800 per revolution: 0.2 deg, 24 per
// packet, 75 packets per 0.1 s sweep), starting at azimuth 0.1 deg (forward, where the simulated
// sweep starts) and turning clockwise. A real VLP-16 fires its 16 lasers 2.304 us apart within a
// sequence; the simulator casts them at once, so a reader that interpolates azimuths by firing time
// (MRPT) places laser id k up to k x 0.0083 deg further on.
//
// HDL-64E (--sensor kitti_hdl64), the HDL-64E S2/S3 manual's layout: 12 blocks of 100 bytes, each a
// block id (0xEEFF upper bank: lasers 0-31, 0xDDFF lower bank: lasers 32-63; bytes FF EE / FF DD on
// the wire), the rotation in 0.01 deg and 32 x (distance in 2 mm units, intensity); the blocks go
// upper, lower, upper, ... at the same rotation: 6 firing columns per packet; then the GPS timestamp
// (microseconds past the hour) and the status type and value bytes (S3: the UTC time and date, the
// GPS status, cycled one per packet). Laser ids: the simulator's rows (row 0 the highest) 0-31 on
// the upper bank, 32-63 on the lower (the real sensor's blocks), within a bank row 2k as id k and
// row 2k+1 as id 16+k (interleaved, as a real HDL-64E's ids are not in elevation order either); the
// elevations go to the calibration file (writeCalibration: a db.xml as Velodyne ships). Column c of
// the 2083 (0.1728 deg) is firing column (c - 1041) mod 2083 from forward, its rotation rounded to
// 0.01 deg (up to 0.005 deg off: 8.7 mm at 100 m); 2083 = 347 x 6 + 1, so the last packet of a sweep
// holds one column and five padded blocks (the following rotations, no returns). 348 packets per
// sweep: 3480 per second at 10 Hz (a real HDL-64E S2 sends ~3472).
//
// Times: the pcap's clock is the simulation's time plus kEpochUtc (2020-01-01 00:00:00 UTC).
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"
#include "suma/sim/lidar_model.hpp"

namespace suma::sim {

class VelodynePcapWriter {
 public:
  static constexpr double kEpochUtc = 1577836800.0;  ///< 2020-01-01 00:00:00 UTC
  enum class Model { kVlp16, kHdl64 };

  /// The Velodyne whose packets carry `model`'s sweeps: the simulator's VLP-16 (16 beams from +15
  /// to -15 deg, 1800 columns) or HDL-64E (kitti_hdl64: 64 beams, 2083 columns); none otherwise.
  static std::optional<Model> modelOf(const LidarModel& model);

  /// Opens `path` for writing; ConfigError unless modelOf(model) has one; InputError when the file
  /// cannot be written.
  VelodynePcapWriter(const std::string& path, const LidarModel& model, double sweep_period_s = 0.1);

  /// One sweep that started at `t_start_s` (simulation time). Its points must come from
  /// simulateScan with this model (each one's beam and column are recovered from its direction);
  /// ranges beyond 131 m are dropped. A position packet goes first: $GPRMC of `fix` (status A), or
  /// status V without a position where there is none (an outage).
  void writeSweep(const Scan& scan, double t_start_s, const std::optional<GnssFix>& fix);

  /// The HDL-64E's calibration as a Velodyne db.xml (what MRPT's VelodyneCalibration reads): each
  /// laser id's elevation, no other correction. InputError when it cannot be written; ConfigError
  /// for the VLP-16 (its geometry is MRPT's default).
  void writeCalibration(const std::string& path) const;

  /// The laser id of the HDL-64E's row (0 the highest).
  static int hdl64LaserOfRow(int row);

  Model model() const { return kind_; }
  const char* modelName() const { return kind_ == Model::kVlp16 ? "VLP-16" : "HDL-64E"; }
  std::size_t dataPackets() const { return data_packets_; }
  std::size_t positionPackets() const { return position_packets_; }

 private:
  void writeRecord(double t_s, int port, const std::uint8_t* payload, std::size_t n);
  void writePosition(double t_start_s, const std::optional<GnssFix>& fix);
  void writeVlp16Data(const Scan& scan, double t_start_s);
  void writeHdl64Data(const Scan& scan, double t_start_s, bool gps_valid);

  std::string path_;
  LidarModel model_;
  Model kind_;
  double period_s_;
  std::ofstream out_;
  std::size_t data_packets_ = 0, position_packets_ = 0;
  std::uint16_t ip_id_ = 0;
};

}  // namespace suma::sim
