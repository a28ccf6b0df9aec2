#pragma once
// A Velodyne through MRPT's own driver (mrpt::hwdrivers::CVelodyneScanner): its UDP data and
// position packets on the network, or the same packets in a pcap capture. Every full rotation MRPT
// assembles becomes a suma Scan (MRPT's generatePointCloud: its calibration, azimuth interpolation
// and range filter; per-point times from the packets' timestamps), every position packet's $GPRMC a
// GnssFix (no altitude: RMC has none). No MRPT in this header.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "suma/io/live_source.hpp"

namespace suma::hwdrivers {

struct VelodyneOptions {
  std::string model = "VLP16";  ///< VLP16, HDL32 or HDL64 (MRPT's names)
  /// Non-empty: read this pcap capture (MRPT's reader, packets to ports 2368 / 8308) instead of UDP.
  std::string pcap_file;
  /// UDP ports of the data and position packets (live). MRPT keeps them in process-wide statics:
  /// one VelodyneSource per process.
  int data_port = 2368;
  int position_port = 8308;
  std::string device_ip;         ///< only packets from this sender (empty: any)
  std::string calibration_file;  ///< Velodyne db.xml; empty: MRPT's default calibration of the model
  /// pcap: 1 = MRPT's pacing (one rotation per 100 ms, a 600 rpm sensor), R = 100/R ms, 0 = as fast
  /// as it reads.
  double pcap_rate = 1.0;
  float min_distance_m = 1.0f;  ///< MRPT's default minimum range
};

class VelodyneSource : public io::LiveSource {
 public:
  /// Opens the capture or binds the UDP ports; throws InputError naming the file or port.
  explicit VelodyneSource(const VelodyneOptions& options);
  ~VelodyneSource() override;
  VelodyneSource(const VelodyneSource&) = delete;
  VelodyneSource& operator=(const VelodyneSource&) = delete;

  bool poll(std::vector<io::LiveEvent>& out) override;
  std::string describe() const override;
  bool canWait() const override;

  /// rotations (complete scans delivered), first_rotation_dropped (1 when the first rotation MRPT
  /// returned was partial), data_packets (in delivered scans), position_packets.
  std::vector<std::pair<std::string, std::int64_t>> counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace suma::hwdrivers
