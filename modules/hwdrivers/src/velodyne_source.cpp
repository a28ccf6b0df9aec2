// The Velodyne through MRPT's CVelodyneScanner (the only file of suma that includes it). MRPT does
// the networking, the pcap reading, the assembly of rotations and the decoding; this file turns its
// observations into suma scans and fixes, and says what went wrong in suma's words.
#include "suma/hwdrivers/velodyne_source.hpp"

#include <cmath>
#include <sstream>

#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/hwdrivers/CVelodyneScanner.h>
#include <mrpt/obs/CObservationGPS.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include "suma/core/errors.hpp"
#include "suma/hwdrivers/nmea_source.hpp"

namespace suma::hwdrivers {

namespace {

using mrpt::obs::CObservationVelodyneScan;
constexpr std::int64_t kNoFrame = InputError::kNoFrame;

/// MRPT's message without its backtrace: the first "Message:" line, else the first line.
std::string firstLine(const std::exception& e) {
  std::istringstream in(e.what());
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("Message:");
    if (at != std::string::npos) return line.substr(line.find_first_not_of(' ', at + 8));
  }
  const std::string what = e.what();
  return what.substr(0, what.find('\n'));
}

/// CVelodyneScanner, with a look at its protected state: whether the pcap held any packet.
class Scanner : public mrpt::hwdrivers::CVelodyneScanner {
 public:
  bool pcapHadNoPacket() const { return !m_pcap_input_file.empty() && m_pcap_file_empty; }
};

/// MRPT's decoder writes into the Scan directly (intensity 0..255 -> 0..1 as io's rawlog reader).
/// MRPT's interface has no virtual destructor; this one lives on the stack only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class ScanWriter final : public CObservationVelodyneScan::PointCloudStorageWrapper {
 public:
  ScanWriter(Scan& scan, double t0) : scan_(scan), t0_(t0) {}
  void reserve(std::size_t n) override {
    scan_.points.reserve(n);
    scan_.time_offset_s.reserve(n);
  }
  void add_point(float x, float y, float z, uint8_t intensity, const mrpt::system::TTimeStamp& t, float,
                 uint16_t) override {
    scan_.points.push_back({x, y, z, static_cast<float>(intensity) / 255.0f});
    scan_.time_offset_s.push_back(static_cast<float>(mrpt::Clock::toDouble(t) - t0_));
  }

 private:
  Scan& scan_;
  double t0_;
};
#pragma GCC diagnostic pop

}  // namespace

struct VelodyneSource::Impl {
  VelodyneOptions options;
  Scanner scanner;
  CObservationVelodyneScan::Ptr held;  ///< the first rotation, until the second says whether it was whole
  bool first_seen = false;
  std::int64_t rotations = 0, first_dropped = 0, data_packets = 0, position_packets = 0;
  std::string where;

  Scan toScan(CObservationVelodyneScan& o) const {
    Scan scan;
    scan.timestamp_s = mrpt::Clock::toDouble(o.timestamp);
    CObservationVelodyneScan::TGeneratePointCloudParameters p;
    p.minDistance = options.min_distance_m;
    ScanWriter writer(scan, scan.timestamp_s);
    o.generatePointCloud(writer, p);
    return scan;
  }

  void deliver(CObservationVelodyneScan& o, std::vector<io::LiveEvent>& out) {
    io::LiveEvent e;
    e.kind = io::LiveEvent::Kind::kScan;
    e.scan = toScan(o);
    ++rotations;
    data_packets += static_cast<std::int64_t>(o.scan_packets.size());
    out.push_back(std::move(e));
  }

  void onScan(const CObservationVelodyneScan::Ptr& o, std::vector<io::LiveEvent>& out) {
    if (!first_seen) {  // the sensor was mid-rotation when we started listening (or the capture began)
      first_seen = true;
      held = o;
      return;
    }
    if (held) {
      // Whole if it has (nearly) the packets of the next one: 90 % allows for a packet lost.
      if (10 * held->scan_packets.size() >= 9 * o->scan_packets.size()) {
        deliver(*held, out);
      } else {
        ++first_dropped;
      }
      held.reset();
    }
    deliver(*o, out);
  }

  void onPosition(const mrpt::obs::CObservationGPS& g, std::vector<io::LiveEvent>& out) {
    ++position_packets;
    io::LiveEvent e;
    e.kind = io::LiveEvent::Kind::kRejectedFix;
    e.fix.timestamp_s = mrpt::Clock::toDouble(g.timestamp);
    const auto type = mrpt::obs::gnss::NMEA_RMC;
    const auto* rmc = g.hasMsgType(type)
                          ? dynamic_cast<const mrpt::obs::gnss::Message_NMEA_RMC*>(g.getMsgByType(type))
                          : nullptr;
    if (!rmc) {
      e.reason = "position packet without a $GPRMC that MRPT parses (none, or empty fields)";
      out.push_back(std::move(e));
      return;
    }
    e.fix.latitude_deg = rmc->fields.latitude_degrees;
    e.fix.longitude_deg = rmc->fields.longitude_degrees;
    e.fix.altitude_m = NAN;  // RMC carries none
    e.fix.nmea_status = rmc->fields.validity_char;
    if (const auto why = liveRejectReason(e.fix)) {
      e.reason = *why;
    } else {
      e.kind = io::LiveEvent::Kind::kFix;
    }
    out.push_back(std::move(e));
  }
};

VelodyneSource::VelodyneSource(const VelodyneOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  const bool pcap = !options.pcap_file.empty();
  m.where = pcap ? options.pcap_file : "udp port " + std::to_string(options.data_port);
  if (options.model != "VLP16" && options.model != "HDL32" && options.model != "HDL64") {
    throw ConfigError("velodyne: unknown model '" + options.model + "' (VLP16, HDL32 or HDL64)");
  }
  if (!pcap && (options.data_port < 1 || options.data_port > 65535 || options.position_port < 1 ||
                options.position_port > 65535 || options.data_port == options.position_port)) {
    throw ConfigError("velodyne: UDP ports must be two different numbers in 1..65535");
  }
  if (!(options.pcap_rate >= 0.0) || !std::isfinite(options.pcap_rate)) {
    throw ConfigError("velodyne: the pcap rate must be >= 0");
  }
  // MRPT keeps the ports in statics, and its pcap filter uses them too: a capture's packets go to
  // the standard ports.
  mrpt::hwdrivers::CVelodyneScanner::VELODYNE_DATA_UDP_PORT =
      static_cast<short>(pcap ? 2368 : options.data_port);
  mrpt::hwdrivers::CVelodyneScanner::VELODYNE_POSITION_UDP_PORT =
      static_cast<short>(pcap ? 8308 : options.position_port);
  mrpt::config::CConfigFileMemory cfg;
  const std::string s = "velodyne";
  cfg.write(s, "model", options.model);
  if (!options.device_ip.empty()) cfg.write(s, "device_ip", options.device_ip);
  if (pcap) {
    cfg.write(s, "pcap_input", options.pcap_file);
    cfg.write(s, "pcap_read_once", true);
    cfg.write(s, "pcap_read_fast", options.pcap_rate == 0.0);
    cfg.write(s, "pcap_read_full_scan_delay_ms", options.pcap_rate > 0.0 ? 100.0 / options.pcap_rate : 0.0);
  }
  cfg.write(s, "pos_packets_min_period", 0.0);  // every position packet (MRPT's default keeps one per 0.5 s)
  try {
    m.scanner.loadConfig(cfg, s);
    // MRPT 2.5.8's loadConfig leaves the model at VLP16 whatever "model" says (its enum lookup fails
    // silently), and initialize() loads the model's default calibration: set it directly.
    using Model = mrpt::hwdrivers::CVelodyneScanner;
    m.scanner.setModelName(options.model == "HDL32"   ? Model::HDL32
                           : options.model == "HDL64" ? Model::HDL64
                                                      : Model::VLP16);
    m.scanner.setPCAPVerbosity(false);
    if (!options.calibration_file.empty() && !m.scanner.loadCalibrationFile(options.calibration_file)) {
      throw InputError(options.calibration_file, kNoFrame, "not a Velodyne calibration file MRPT can read");
    }
    m.scanner.initialize();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(m.where, kNoFrame,
                     "the Velodyne driver (MRPT CVelodyneScanner) refused it: " + firstLine(e));
  }
}

VelodyneSource::~VelodyneSource() = default;

bool VelodyneSource::poll(std::vector<io::LiveEvent>& out) {
  Impl& m = *impl_;
  const bool pcap = !m.options.pcap_file.empty();
  // UDP: MRPT polls each socket for 1 ms; up to ~40 calls here is the bounded amount of work.
  for (int call = 0; call < (pcap ? 1 : 40); ++call) {
    CObservationVelodyneScan::Ptr scan;
    mrpt::obs::CObservationGPS::Ptr gps;
    bool more = false;
    try {
      more = m.scanner.getNextObservation(scan, gps);
    } catch (const std::exception& e) {
      throw InputError(m.where, kNoFrame, "the Velodyne driver failed: " + firstLine(e));
    }
    if (pcap && m.scanner.pcapHadNoPacket()) {
      throw InputError(m.where, kNoFrame,
                       "no Velodyne packets in this pcap (UDP to port 2368 or 8308): not a Velodyne capture");
    }
    if (gps) m.onPosition(*gps, out);
    if (scan) m.onScan(scan, out);
    if (!more) {
      if (!pcap) throw InputError(m.where, kNoFrame, "the Velodyne driver stopped receiving");
      if (m.held) {  // a capture of a single (partial) rotation
        ++m.first_dropped;
        m.held.reset();
      }
      return false;
    }
    if (!out.empty()) break;
  }
  return true;
}

std::string VelodyneSource::describe() const {
  const auto& o = impl_->options;
  return "Velodyne " + o.model + " (MRPT CVelodyneScanner) " +
         (o.pcap_file.empty()
              ? "on UDP ports " + std::to_string(o.data_port) + " / " + std::to_string(o.position_port)
              : "pcap " + o.pcap_file);
}

bool VelodyneSource::canWait() const { return !impl_->options.pcap_file.empty(); }

std::vector<std::pair<std::string, std::int64_t>> VelodyneSource::counters() const {
  return {{"velodyne_rotations", impl_->rotations},
          {"velodyne_first_rotation_dropped", impl_->first_dropped},
          {"velodyne_data_packets", impl_->data_packets},
          {"velodyne_position_packets", impl_->position_packets}};
}

}  // namespace suma::hwdrivers
