#include "suma/sim/velodyne_pcap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <functional>
#include <utility>
#include <vector>

#include "suma/core/errors.hpp"

namespace suma::sim {

namespace {

constexpr int kBeams = 16, kColumns = 1800, kBlocks = 12, kDataSize = 1206, kPositionSize = 554;
constexpr int kHdlBeams = 64, kHdlColumns = 2083, kHdlForward = 1041;  // column 1041's centre: azimuth 0

void put16(std::uint8_t* p, unsigned v) {  // little endian, as the sensor sends its fields
  p[0] = static_cast<std::uint8_t>(v & 0xff);
  p[1] = static_cast<std::uint8_t>(v >> 8 & 0xff);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i) & 0xff);
}

/// Microseconds past the top of the hour of pcap time t.
std::uint32_t usPastHour(double t) {
  const double us = std::floor(t * 1e6 + 0.5);
  return static_cast<std::uint32_t>(std::fmod(us, 3600e6));
}

/// NMEA ddmm.mmmmmm / dddmm.mmmmmm of |deg|.
std::string nmeaAngle(double deg, int degree_digits) {
  const double a = std::abs(deg);
  int d = static_cast<int>(std::floor(a));
  double m = (a - d) * 60.0;
  if (m >= 59.9999995) {
    m = 0.0;
    ++d;
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%0*d%09.6f", degree_digits, d, m);
  return buf;
}

struct CivilDate {
  int year, month, day;
};

/// The UTC date of `secs` since 1970 (H. Hinnant's civil_from_days).
CivilDate civilDate(long long secs) {
  const long long z = secs / 86400 + 719468;
  const long long era = z / 146097;
  const long long doe = z - era * 146097;
  const long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long long mp = (5 * doy + 2) / 153;
  CivilDate c;
  c.day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  c.month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  c.year = static_cast<int>(yoe + era * 400 + (c.month <= 2 ? 1 : 0));
  return c;
}

std::string withChecksum(const std::string& body) {
  unsigned x = 0;
  for (const char c : body) x ^= static_cast<unsigned char>(c);
  char cs[8];
  std::snprintf(cs, sizeof(cs), "*%02X\r\n", x);
  return "$" + body + cs;
}

}  // namespace

std::optional<VelodynePcapWriter::Model> VelodynePcapWriter::modelOf(const LidarModel& model) {
  bool vlp16 = model.columns == kColumns && model.elevations_deg.size() == kBeams;
  for (int r = 0; vlp16 && r < kBeams; ++r)
    vlp16 = std::abs(model.elevations_deg[static_cast<std::size_t>(r)] - (15.0 - 2.0 * r)) < 1e-9;
  if (vlp16) return Model::kVlp16;
  bool hdl64 = model.columns == kHdlColumns && model.elevations_deg.size() == kHdlBeams;
  for (int r = 1; hdl64 && r < kHdlBeams; ++r)  // top first, as the laser mapping needs
    hdl64 = model.elevations_deg[static_cast<std::size_t>(r)] <
            model.elevations_deg[static_cast<std::size_t>(r - 1)];
  if (hdl64) return Model::kHdl64;
  return std::nullopt;
}

int VelodynePcapWriter::hdl64LaserOfRow(int row) { return row / 32 * 32 + row % 2 * 16 + row % 32 / 2; }

VelodynePcapWriter::VelodynePcapWriter(const std::string& path, const LidarModel& model,
                                       double sweep_period_s)
    : path_(path), model_(model), kind_(Model::kVlp16), period_s_(sweep_period_s) {
  const auto kind = modelOf(model);
  if (!kind) {
    throw ConfigError(
        "--pcap writes VLP-16 or HDL-64E packets: it needs --sensor vlp16 (16 beams +15..-15 deg, "
        "1800 columns) or kitti_hdl64 (64 beams, 2083 columns), not " +
        model.name);
  }
  kind_ = *kind;
  if (!(sweep_period_s > 0.0)) throw ConfigError("pcap: the sweep period must be positive");
  out_.open(path, std::ios::binary | std::ios::trunc);
  std::uint8_t header[24] = {};
  put32(header, 0xa1b2c3d4u);  // classic pcap, microseconds
  put16(header + 4, 2);
  put16(header + 6, 4);
  put32(header + 16, 65535);  // snap length
  put32(header + 20, 1);      // LINKTYPE_ETHERNET
  out_.write(reinterpret_cast<const char*>(header), sizeof(header));
  if (!out_) throw InputError(path, InputError::kNoFrame, "cannot write the pcap");
}

void VelodynePcapWriter::writeRecord(double t_s, int port, const std::uint8_t* payload, std::size_t n) {
  std::vector<std::uint8_t> frame(42 + n, 0);
  std::uint8_t* e = frame.data();
  std::memset(e, 0xff, 6);                                               // broadcast, as the sensor sends
  const std::uint8_t src_mac[6] = {0x60, 0x76, 0x88, 0x00, 0x00, 0x01};  // Velodyne's OUI
  std::memcpy(e + 6, src_mac, 6);
  e[12] = 0x08;  // IPv4
  std::uint8_t* ip = e + 14;
  ip[0] = 0x45;
  const unsigned total = static_cast<unsigned>(20 + 8 + n);
  ip[2] = static_cast<std::uint8_t>(total >> 8);
  ip[3] = static_cast<std::uint8_t>(total & 0xff);
  ip[4] = static_cast<std::uint8_t>(ip_id_ >> 8);
  ip[5] = static_cast<std::uint8_t>(ip_id_ & 0xff);
  ++ip_id_;
  ip[6] = 0x40;  // don't fragment
  ip[8] = 64;    // TTL
  ip[9] = 17;    // UDP
  const std::uint8_t src[4] = {192, 168, 1, 201}, dst[4] = {255, 255, 255, 255};
  std::memcpy(ip + 12, src, 4);
  std::memcpy(ip + 16, dst, 4);
  std::uint32_t sum = 0;
  for (int i = 0; i < 20; i += 2) sum += static_cast<std::uint32_t>(ip[i] << 8 | ip[i + 1]);
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  ip[10] = static_cast<std::uint8_t>(~sum >> 8 & 0xff);
  ip[11] = static_cast<std::uint8_t>(~sum & 0xff);
  std::uint8_t* udp = ip + 20;
  udp[0] = udp[2] = static_cast<std::uint8_t>(port >> 8);
  udp[1] = udp[3] = static_cast<std::uint8_t>(port & 0xff);
  const unsigned ulen = static_cast<unsigned>(8 + n);
  udp[4] = static_cast<std::uint8_t>(ulen >> 8);
  udp[5] = static_cast<std::uint8_t>(ulen & 0xff);  // checksum 0: none (allowed for IPv4)
  std::memcpy(udp + 8, payload, n);
  const double t = kEpochUtc + t_s;
  std::uint8_t rec[16];
  const double sec = std::floor(t);
  std::uint32_t usec = static_cast<std::uint32_t>(std::llround((t - sec) * 1e6));
  std::uint32_t isec = static_cast<std::uint32_t>(sec);
  if (usec >= 1000000) {
    usec -= 1000000;
    ++isec;
  }
  put32(rec, isec);
  put32(rec + 4, usec);
  put32(rec + 8, static_cast<std::uint32_t>(frame.size()));
  put32(rec + 12, static_cast<std::uint32_t>(frame.size()));
  out_.write(reinterpret_cast<const char*>(rec), 16);
  out_.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  if (!out_) throw InputError(path_, InputError::kNoFrame, "cannot write the pcap (disk full?)");
}

void VelodynePcapWriter::writeSweep(const Scan& scan, double t_start_s, const std::optional<GnssFix>& fix) {
  writePosition(t_start_s, fix);
  if (kind_ == Model::kVlp16) {
    writeVlp16Data(scan, t_start_s);
  } else {
    writeHdl64Data(scan, t_start_s, fix.has_value());
  }
}

void VelodynePcapWriter::writePosition(double t_start_s, const std::optional<GnssFix>& fix) {
  // Position packet: $GPRMC at the sweep's start.
  const double t = kEpochUtc + t_start_s;
  const auto secs = static_cast<long long>(std::floor(t));
  const int day_s = static_cast<int>(secs % 86400);
  const double frac = t - static_cast<double>(secs);
  const CivilDate c = civilDate(secs);
  char hms[32], date[16];
  std::snprintf(hms, sizeof(hms), "%02d%02d%05.2f", day_s / 3600, day_s / 60 % 60, day_s % 60 + frac);
  std::snprintf(date, sizeof(date), "%02d%02d%02d", c.day, c.month, c.year % 100);
  std::string body = std::string("GPRMC,") + hms;
  if (fix) {
    body += ",A," + nmeaAngle(fix->latitude_deg, 2) + (fix->latitude_deg < 0 ? ",S," : ",N,") +
            nmeaAngle(fix->longitude_deg, 3) + (fix->longitude_deg < 0 ? ",W," : ",E,") + "0.0,0.0," + date +
            ",,,A";
  } else {
    body += ",V,,,,,,," + std::string(date) + ",,,N";
  }
  const std::string sentence = withChecksum(body);
  std::array<std::uint8_t, kPositionSize> p{};
  put32(p.data() + 198, usPastHour(t));
  p[202] = 2;  // PPS locked
  std::memcpy(p.data() + 206, sentence.data(), std::min<std::size_t>(sentence.size(), kPositionSize - 206));
  writeRecord(t_start_s, 8308, p.data(), p.size());
  ++position_packets_;
}

void VelodynePcapWriter::writeVlp16Data(const Scan& scan, double t_start_s) {
  // Data packets: the returns on a [sequence][laser id] grid (0: no return).
  std::vector<std::uint16_t> dist(static_cast<std::size_t>(kColumns * kBeams), 0);
  std::vector<std::uint8_t> refl(dist.size(), 0);
  const double step = model_.azimuthStepDeg();
  for (const Point& p : scan.points) {
    const double xy = std::hypot(static_cast<double>(p.x), static_cast<double>(p.y));
    const double r = std::sqrt(xy * xy + static_cast<double>(p.z) * p.z);
    const double el = std::atan2(static_cast<double>(p.z), xy) * 180.0 / M_PI;
    const int row = static_cast<int>(std::lround((15.0 - el) / 2.0));
    const double az = std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)) * 180.0 / M_PI;
    int col = static_cast<int>(std::lround((180.0 - az) / step - 0.5));
    col = ((col % kColumns) + kColumns) % kColumns;
    if (row < 0 || row >= kBeams || !(r < 65535 * 0.002)) continue;
    const int e = 15 - 2 * row;                                  // elevation, degrees
    const int laser = e < 0 ? e + 15 : e;                        // the VLP-16's interleaved ids
    const int seq = (col - kColumns / 2 + kColumns) % kColumns;  // firing order: forward first
    const std::size_t k = static_cast<std::size_t>(seq) * kBeams + static_cast<std::size_t>(laser);
    dist[k] = static_cast<std::uint16_t>(std::lround(r / 0.002));
    refl[k] = static_cast<std::uint8_t>(
        std::lround(std::clamp(static_cast<double>(p.intensity), 0.0, 1.0) * 255.0));
  }
  const int per_packet = 2 * kBlocks;
  for (int first = 0; first < kColumns; first += per_packet) {
    std::array<std::uint8_t, kDataSize> pkt{};
    for (int b = 0; b < kBlocks; ++b) {
      std::uint8_t* blk = pkt.data() + static_cast<std::ptrdiff_t>(100) * b;
      blk[0] = 0xff;  // 0xFFEE, little endian on the wire
      blk[1] = 0xee;
      const int seq = first + 2 * b;
      // The sequence's azimuth (its column's centre, clockwise from forward), 0.01 deg.
      const int az = (10 + 20 * seq) % 36000;
      put16(blk + 2, static_cast<unsigned>(az));
      for (int f = 0; f < 2; ++f) {
        for (int laser = 0; laser < kBeams; ++laser) {
          const std::size_t k = static_cast<std::size_t>(seq + f) * kBeams + static_cast<std::size_t>(laser);
          std::uint8_t* ret = blk + 4 + static_cast<std::ptrdiff_t>(3) * (16 * f + laser);
          put16(ret, dist[k]);
          ret[2] = refl[k];
        }
      }
    }
    const double t = t_start_s + period_s_ * first / kColumns;
    put32(pkt.data() + 1200, usPastHour(kEpochUtc + t));
    pkt[1204] = 0x37;  // strongest return
    pkt[1205] = 0x22;  // VLP-16
    writeRecord(t, 2368, pkt.data(), pkt.size());
    ++data_packets_;
  }
}

void VelodynePcapWriter::writeHdl64Data(const Scan& scan, double t_start_s, bool gps_valid) {
  // The returns on a [firing column][laser id] grid (0: no return).
  const std::size_t cells = static_cast<std::size_t>(kHdlColumns) * kHdlBeams;
  std::vector<std::uint16_t> dist(cells, 0);
  std::vector<std::uint8_t> refl(cells, 0);
  const double step = model_.azimuthStepDeg();
  const std::vector<double>& elev = model_.elevations_deg;  // descending
  for (const Point& p : scan.points) {
    const double xy = std::hypot(static_cast<double>(p.x), static_cast<double>(p.y));
    const double r = std::sqrt(xy * xy + static_cast<double>(p.z) * p.z);
    const double el = std::atan2(static_cast<double>(p.z), xy) * 180.0 / M_PI;
    // The nearest beam: the first elevation below el or the one above it.
    const auto below = std::lower_bound(elev.begin(), elev.end(), el, std::greater<double>());
    int row = static_cast<int>(below - elev.begin());
    if (row == kHdlBeams || (row > 0 && elev[static_cast<std::size_t>(row - 1)] - el < el - *below)) --row;
    const double az = std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)) * 180.0 / M_PI;
    int col = static_cast<int>(std::lround((180.0 - az) / step - 0.5));
    col = ((col % kHdlColumns) + kHdlColumns) % kHdlColumns;
    if (!(r < 65535 * 0.002)) continue;
    const int seq = (col - kHdlForward + kHdlColumns) % kHdlColumns;  // firing order: forward first
    const std::size_t k =
        static_cast<std::size_t>(seq) * kHdlBeams + static_cast<std::size_t>(hdl64LaserOfRow(row));
    dist[k] = static_cast<std::uint16_t>(std::lround(r / 0.002));
    refl[k] = static_cast<std::uint8_t>(
        std::lround(std::clamp(static_cast<double>(p.intensity), 0.0, 1.0) * 255.0));
  }
  constexpr int per_packet = kBlocks / 2;  // an upper and a lower block per firing column
  for (int first = 0; first < kHdlColumns; first += per_packet) {
    std::array<std::uint8_t, kDataSize> pkt{};
    for (int b = 0; b < kBlocks; ++b) {
      std::uint8_t* blk = pkt.data() + static_cast<std::ptrdiff_t>(100) * b;
      const int bank = b % 2;  // 0: upper (ids 0-31), 1: lower (ids 32-63)
      put16(blk, bank == 0 ? 0xeeffu : 0xddffu);
      const int seq = first + b / 2;  // past the sweep's last column: padding, the rotation goes on
      put16(blk + 2, static_cast<unsigned>(std::lround(seq * 36000.0 / kHdlColumns) % 36000));
      if (seq >= kHdlColumns) continue;
      for (int i = 0; i < 32; ++i) {
        const std::size_t k =
            static_cast<std::size_t>(seq) * kHdlBeams + static_cast<std::size_t>(32 * bank + i);
        std::uint8_t* ret = blk + 4 + static_cast<std::ptrdiff_t>(3) * i;
        put16(ret, dist[k]);
        ret[2] = refl[k];
      }
    }
    const double t = t_start_s + period_s_ * first / kHdlColumns;
    put32(pkt.data() + 1200, usPastHour(kEpochUtc + t));
    // Status type and value (S3): the UTC time and date, then the GPS status, one per packet.
    const auto secs = static_cast<long long>(std::floor(kEpochUtc + t));
    const CivilDate c = civilDate(secs);
    const int day_s = static_cast<int>(secs % 86400);
    const std::array<std::pair<char, int>, 7> status = {{{'H', day_s / 3600},
                                                         {'M', day_s / 60 % 60},
                                                         {'S', day_s % 60},
                                                         {'D', c.day},
                                                         {'N', c.month},
                                                         {'Y', c.year % 100},
                                                         {'G', gps_valid ? 'A' : 'V'}}};
    const auto& [type, value] = status[data_packets_ % status.size()];
    pkt[1204] = static_cast<std::uint8_t>(type);
    pkt[1205] = static_cast<std::uint8_t>(value);
    writeRecord(t, 2368, pkt.data(), pkt.size());
    ++data_packets_;
  }
}

void VelodynePcapWriter::writeCalibration(const std::string& path) const {
  if (kind_ != Model::kHdl64) throw ConfigError("pcap: a calibration file is written for the HDL-64E only");
  std::ofstream f(path, std::ios::trunc);
  f << "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\" ?>\n"
       "<!DOCTYPE boost_serialization>\n"
       "<boost_serialization signature=\"serialization::archive\" version=\"4\">\n"
       "<!-- suma sim: the simulated HDL-64E (kitti_hdl64), row r of the simulator as laser id\n"
       "     (r / 32) * 32 + (r % 2) * 16 + (r % 32) / 2; elevations only (the table raised by the\n"
       "     unit's common offset, as suma corrects KITTI's data), no other correction -->\n"
       "<DB class_id=\"0\" tracking_level=\"0\" version=\"0\">\n"
       "\t<distLSB_>0.2</distLSB_>\n"
       "\t<enabled_ class_id=\"1\" tracking_level=\"0\" version=\"0\">\n"
       "\t\t<count>64</count>\n";
  for (int id = 0; id < kHdlBeams; ++id) f << "\t\t<item>1</item>\n";
  f << "\t</enabled_>\n"
       "\t<points_ class_id=\"2\" tracking_level=\"0\" version=\"0\">\n"
       "\t\t<count>64</count>\n"
       "\t\t<item_version>1</item_version>\n";
  std::array<int, kHdlBeams> row_of{};
  for (int r = 0; r < kHdlBeams; ++r) row_of[static_cast<std::size_t>(hdl64LaserOfRow(r))] = r;
  for (int id = 0; id < kHdlBeams; ++id) {
    char el[32];
    std::snprintf(el, sizeof(el), "%.6f",
                  model_.elevations_deg[static_cast<std::size_t>(row_of[static_cast<std::size_t>(id)])] +
                      model_.elevation_bias_deg);
    f << "\t\t<item class_id=\"3\" tracking_level=\"0\" version=\"1\">\n"
      << "\t\t\t<px class_id=\"4\" tracking_level=\"1\" version=\"1\" object_id=\"_" << id << "\">\n"
      << "\t\t\t\t<id_>" << id << "</id_>\n"
      << "\t\t\t\t<rotCorrection_>0</rotCorrection_>\n"
      << "\t\t\t\t<vertCorrection_>" << el << "</vertCorrection_>\n"
      << "\t\t\t\t<distCorrection_>0</distCorrection_>\n"
      << "\t\t\t\t<distCorrectionX_>0</distCorrectionX_>\n"
      << "\t\t\t\t<distCorrectionY_>0</distCorrectionY_>\n"
      << "\t\t\t\t<vertOffsetCorrection_>0</vertOffsetCorrection_>\n"
      << "\t\t\t\t<horizOffsetCorrection_>0</horizOffsetCorrection_>\n"
      << "\t\t\t\t<focalDistance_>0</focalDistance_>\n"
      << "\t\t\t\t<focalSlope_>0</focalSlope_>\n"
      << "\t\t\t</px>\n"
      << "\t\t</item>\n";
  }
  f << "\t</points_>\n</DB>\n</boost_serialization>\n";
  if (!f) throw InputError(path, InputError::kNoFrame, "cannot write the calibration file");
}

}  // namespace suma::sim
