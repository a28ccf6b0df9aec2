#pragma once
// What a Velodyne VLP-16 puts on the wire, for simulated sweeps: a pcap capture (classic format,
// Ethernet / IPv4 / UDP from 192.168.1.201) of its 1206-byte data packets to port 2368 and its
// 554-byte position packets with a $GPRMC sentence to port 8308, in the layout of the VLP-16 user
// manual: 12 blocks of 0xFFEE, an azimuth in 0.01 deg and 2 firing sequences x 16 lasers of
// (distance in 2 mm units, reflectivity); then the timestamp (microseconds past the hour), the
// return mode (0x37 strongest) and the product id (0x22 VLP-16). Laser ids are the sensor's
// interleaved order (id 2k: -15 + 2k deg, id 2k+1: 1 + 2k deg).
//
// The sweep's columns map one to one onto firing sequences (the simulator's 1800 columns per
// revolution: 0.2 deg, 24 per packet, 75 packets per 0.1 s sweep), starting at azimuth 0.1 deg
// (forward, where the simulated sweep starts) and turning clockwise. A real VLP-16 fires its 16
// lasers 2.304 us apart within a sequence; the simulator casts them at once, so a reader that
// interpolates azimuths by firing time (MRPT) places laser id k up to k x 0.0083 deg further on.
// Times: the pcap's clock is the simulation's time plus kEpochUtc (2020-01-01 00:00:00 UTC).
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "suma/core/gnss.hpp"
#include "suma/core/scan.hpp"
#include "suma/sim/lidar_model.hpp"

namespace suma::sim {

class Vlp16PcapWriter {
 public:
  static constexpr double kEpochUtc = 1577836800.0;  ///< 2020-01-01 00:00:00 UTC

  /// Opens `path` for writing; ConfigError unless `model` is the simulator's VLP-16 (16 beams from
  /// +15 to -15 deg, 1800 columns); InputError when the file cannot be written.
  Vlp16PcapWriter(const std::string& path, const LidarModel& model, double sweep_period_s = 0.1);

  /// One sweep that started at `t_start_s` (simulation time). Its points must come from
  /// simulateScan with this model (each one's beam and column are recovered from its direction);
  /// ranges beyond 131 m are dropped. A position packet goes first: $GPRMC of `fix` (status A), or
  /// status V without a position where there is none (an outage).
  void writeSweep(const Scan& scan, double t_start_s, const std::optional<GnssFix>& fix);

  std::size_t dataPackets() const { return data_packets_; }
  std::size_t positionPackets() const { return position_packets_; }

 private:
  void writeRecord(double t_s, int port, const std::uint8_t* payload, std::size_t n);

  std::string path_;
  LidarModel model_;
  double period_s_;
  std::ofstream out_;
  std::size_t data_packets_ = 0, position_packets_ = 0;
  std::uint16_t ip_id_ = 0;
};

}  // namespace suma::sim
