// NMEA receivers through MRPT's NMEA parser (CGPSInterface::parse_NMEA) on lines read from a file
// or MRPT's CSerialPort. The line reading is this file's; the parsing of each sentence is MRPT's.
// Not CGPSInterface::doProcess itself: it drops every sentence it cannot parse without a word, and
// a driver must count and name what it rejects (docs/decisions.md 78).
#include "suma/hwdrivers/nmea_source.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include <mrpt/comms/CSerialPort.h>
#include <mrpt/hwdrivers/CGPSInterface.h>
#include <mrpt/obs/CObservationGPS.h>

#include "suma/core/errors.hpp"
#include "suma/geo/georef.hpp"

namespace suma::hwdrivers {

namespace {

namespace gnss = mrpt::obs::gnss;
constexpr std::int64_t kNoFrame = InputError::kNoFrame;

template <class M>
const M* message(const mrpt::obs::CObservationGPS& o) {
  const auto type = static_cast<gnss::gnss_message_type_t>(M::msg_type);
  return o.hasMsgType(type) ? dynamic_cast<const M*>(o.getMsgByType(type)) : nullptr;
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
std::int64_t daysFromCivil(int y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return static_cast<std::int64_t>(era) * 146097 + doe - 719468;
}

/// The sentence's checksum ("*hh" after the XOR of the characters between '$' and '*'): nullopt
/// when it has none, else whether it matches.
std::optional<bool> checksumOk(const std::string& s) {
  const auto star = s.rfind('*');
  if (star == std::string::npos || star + 3 > s.size()) return std::nullopt;
  unsigned x = 0;
  for (std::size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(s[i]);
  unsigned given = 0;
  for (std::size_t i = star + 1; i < star + 3; ++i) {
    const char c = s[i];
    const int v = c >= '0' && c <= '9'   ? c - '0'
                  : c >= 'A' && c <= 'F' ? c - 'A' + 10
                  : c >= 'a' && c <= 'f' ? c - 'a' + 10
                                         : -1;
    if (v < 0) return false;
    given = given * 16 + static_cast<unsigned>(v);
  }
  return given == x;
}

/// "GGA" of "$GPGGA,...", "" when the line has no sentence name.
std::string sentenceType(const std::string& s) {
  const auto comma = s.find(',');
  if (s.size() < 6 || s[0] != '$' || comma == std::string::npos || comma < 4) return "";
  return s.substr(comma - 3, 3);
}

/// GGA and RMC of one UTC time of day, merged into one fix.
class Epochs {
 public:
  explicit Epochs(std::int64_t* counters) : c_(counters) {}

  void feed(std::string line, std::vector<io::LiveEvent>& out) {
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' '))
      line.pop_back();
    const auto dollar = line.find('$');
    if (dollar == std::string::npos) return;  // comments, blank lines, binary noise
    line = line.substr(dollar);
    ++c_[kSentences];
    const std::string type = sentenceType(line);
    const bool gga = type == "GGA", rmc = type == "RMC";
    ++c_[gga ? kGga : rmc ? kRmc : kOther];
    if (const auto ok = checksumOk(line); ok && !*ok) {
      if (gga || rmc) reject(type + ": bad checksum", out);
      return;
    }
    mrpt::obs::CObservationGPS obs;
    bool parsed = false;
    try {
      parsed = mrpt::hwdrivers::CGPSInterface::parse_NMEA(line, obs, false);
    } catch (const std::exception&) {
      parsed = false;  // MRPT threw on it (e.g. an impossible date): as unparsable
    }
    if (!gga && !rmc) {
      if (parsed) {
        if (const auto* zda = message<gnss::Message_NMEA_ZDA>(obs)) {
          setDate(zda->fields.date_year, zda->fields.date_month, zda->fields.date_day);
        }
      }
      return;
    }
    if (!parsed) {
      reject(type + ": empty or malformed fields (MRPT's parser refused it)", out);
      return;
    }
    if (gga) {
      const auto* m = message<gnss::Message_NMEA_GGA>(obs);
      if (!m) return;
      const auto& f = m->fields;
      openEpoch(secondsOfDay(f.UTCTime), out);
      pending_->have_gga = true;
      pending_->fix.latitude_deg = f.latitude_degrees;
      pending_->fix.longitude_deg = f.longitude_degrees;
      pending_->fix.altitude_m = f.altitude_meters;  // above MSL (GGA's antenna altitude)
      pending_->fix.quality = f.fix_quality;
      pending_->fix.fix_mode = f.fix_quality;
      pending_->fix.num_satellites = f.satellitesUsed;
      if (f.thereis_HDOP) pending_->fix.hdop = f.HDOP;
    } else {
      const auto* m = message<gnss::Message_NMEA_RMC>(obs);
      if (!m) return;
      const auto& f = m->fields;
      setDate(f.date_year, f.date_month, f.date_day);
      openEpoch(secondsOfDay(f.UTCTime), out);
      pending_->have_rmc = true;
      pending_->fix.nmea_status = f.validity_char;
      if (f.positioning_mode == 'N') pending_->fix.nmea_status = 'V';  // NMEA 2.3 mode "not valid"
      if (!pending_->have_gga) {
        pending_->fix.latitude_deg = f.latitude_degrees;
        pending_->fix.longitude_deg = f.longitude_degrees;
      }
    }
  }

  void finish(std::vector<io::LiveEvent>& out) { flush(out); }

  enum Counter { kSentences, kGga, kRmc, kOther, kEpochs, kCount };

 private:
  struct Pending {
    double seconds_of_day = 0.0;
    bool have_gga = false, have_rmc = false;
    GnssFix fix;
  };

  static double secondsOfDay(const gnss::UTC_time& t) { return 3600.0 * t.hour + 60.0 * t.minute + t.sec; }

  void setDate(int y, int m, int d) {
    if (m < 1 || m > 12 || d < 1 || d > 31) return;
    if (y < 100) y += y < 80 ? 2000 : 1900;
    day_ = daysFromCivil(y, m, d);
  }

  void openEpoch(double seconds_of_day, std::vector<io::LiveEvent>& out) {
    if (pending_ && std::abs(pending_->seconds_of_day - seconds_of_day) < 1e-3) return;
    flush(out);
    pending_ = Pending{};
    pending_->seconds_of_day = seconds_of_day;
    pending_->fix.altitude_m = NAN;
  }

  void flush(std::vector<io::LiveEvent>& out) {
    if (!pending_) return;
    ++c_[kEpochs];
    Pending p = *pending_;
    pending_.reset();
    // The date: the stream's last RMC / ZDA date, else today's (a live receiver's GGA-only stream).
    std::int64_t day = day_;
    if (day < 0) day = static_cast<std::int64_t>(std::time(nullptr)) / 86400;
    if (last_seconds_ >= 0.0 && p.seconds_of_day + 43200.0 < last_seconds_ && day == last_day_)
      ++day;  // midnight
    last_seconds_ = p.seconds_of_day;
    last_day_ = day;
    p.fix.timestamp_s = 86400.0 * static_cast<double>(day) + p.seconds_of_day;
    io::LiveEvent e;
    e.fix = p.fix;
    if (const auto why = liveRejectReason(p.fix)) {
      e.kind = io::LiveEvent::Kind::kRejectedFix;
      e.reason = *why;
    } else {
      e.kind = io::LiveEvent::Kind::kFix;
    }
    out.push_back(std::move(e));
  }

  void reject(const std::string& why, std::vector<io::LiveEvent>& out) {
    io::LiveEvent e;
    e.kind = io::LiveEvent::Kind::kRejectedFix;
    e.fix.latitude_deg = e.fix.longitude_deg = e.fix.altitude_m = NAN;
    e.reason = why;
    out.push_back(std::move(e));
  }

  std::int64_t* c_;
  std::optional<Pending> pending_;
  std::int64_t day_ = -1, last_day_ = -1;
  double last_seconds_ = -1.0;
};

}  // namespace

std::optional<std::string> liveRejectReason(const GnssFix& fix) {
  GnssFix f = fix;
  if (std::isnan(f.altitude_m)) f.altitude_m = 0.0;  // 2D fixes are published; see the header
  return geo::rejectReason(f);
}

struct NmeaSource::Impl {
  NmeaOptions options;
  std::int64_t counters[Epochs::kCount] = {};
  Epochs epochs{counters};
  std::ifstream file;
  std::unique_ptr<mrpt::comms::CSerialPort> serial;
  std::string partial;  ///< serial: the bytes of an unfinished line
  std::chrono::steady_clock::time_point last_byte = std::chrono::steady_clock::now();
  bool ended = false;
};

NmeaSource::NmeaSource(const NmeaOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  if (options.file.empty() == options.serial_port.empty()) {
    throw ConfigError("nmea: give exactly one of a file and a serial port");
  }
  if (!options.file.empty()) {
    m.file.open(options.file, std::ios::binary);
    if (!m.file) throw InputError(options.file, kNoFrame, "cannot open the NMEA log");
    return;
  }
  if (options.baud <= 0) throw ConfigError("nmea: the baud rate must be positive");
  try {
    m.serial = std::make_unique<mrpt::comms::CSerialPort>();
    m.serial->open(options.serial_port);
    m.serial->setConfig(options.baud, 0, 8, 1);
    m.serial->setTimeouts(1, 0, 1, 1, 1);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw InputError(options.serial_port, kNoFrame,
                     "cannot open the serial port (MRPT CSerialPort): " + what.substr(0, what.find('\n')));
  }
}

NmeaSource::~NmeaSource() = default;

bool NmeaSource::poll(std::vector<io::LiveEvent>& out) {
  Impl& m = *impl_;
  if (m.ended) return false;
  if (m.file.is_open()) {
    std::string line;
    for (int i = 0; i < 64; ++i) {  // a bounded piece of the file per call
      if (!std::getline(m.file, line)) {
        m.epochs.finish(out);
        m.ended = true;
        return !out.empty();
      }
      m.epochs.feed(line, out);
    }
    return true;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
  char buf[512];
  while (std::chrono::steady_clock::now() < until) {
    std::size_t n = 0;
    try {
      n = m.serial->Read(buf, sizeof(buf));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      throw InputError(m.options.serial_port, kNoFrame, "reading failed: " + what.substr(0, what.find('\n')));
    }
    if (n == 0) {
      // A receiver sends an epoch's sentences in one burst: 0.3 s of silence ends the epoch (else
      // it would wait for the next epoch's first sentence).
      if (std::chrono::steady_clock::now() - m.last_byte > std::chrono::milliseconds(300))
        m.epochs.finish(out);
      // Nothing waiting: back to the caller, which may poll a Velodyne in the same thread.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      return true;
    }
    m.last_byte = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      if (buf[i] == '\n' || buf[i] == '\r') {
        if (!m.partial.empty()) m.epochs.feed(m.partial, out);
        m.partial.clear();
      } else if (m.partial.size() < 1024) {  // NMEA lines are <= 82 characters; MRPT reads <= 1024
        m.partial.push_back(buf[i]);
      }
    }
  }
  return true;
}

std::string NmeaSource::describe() const {
  const auto& o = impl_->options;
  return "NMEA (MRPT CGPSInterface parser) " +
         (o.file.empty() ? "serial " + o.serial_port + " @ " + std::to_string(o.baud) + " baud"
                         : "log " + o.file);
}

bool NmeaSource::canWait() const { return impl_->file.is_open(); }

std::vector<std::pair<std::string, std::int64_t>> NmeaSource::counters() const {
  const auto* c = impl_->counters;
  return {{"nmea_sentences", c[Epochs::kSentences]},
          {"nmea_gga", c[Epochs::kGga]},
          {"nmea_rmc", c[Epochs::kRmc]},
          {"nmea_other", c[Epochs::kOther]},
          {"nmea_epochs", c[Epochs::kEpochs]}};
}

NmeaLogSummary summarizeNmeaLog(const std::string& path) {
  NmeaSource source(NmeaOptions{path, "", 4800});
  NmeaLogSummary s;
  std::vector<io::LiveEvent> events;
  while (true) {
    events.clear();
    const bool more = source.poll(events);
    for (const auto& e : events) {
      if (e.kind == io::LiveEvent::Kind::kFix) {
        ++s.fixes;
        if (std::isfinite(e.fix.altitude_m)) ++s.fixes_3d;
        s.usable.push_back(e.fix);
      } else if (e.kind == io::LiveEvent::Kind::kRejectedFix) {
        ++s.rejected[e.reason];
      }
    }
    if (!more) break;
  }
  for (const auto& [name, value] : source.counters()) {
    if (name == "nmea_sentences") s.sentences = static_cast<std::size_t>(value);
    if (name == "nmea_gga") s.gga = static_cast<std::size_t>(value);
    if (name == "nmea_rmc") s.rmc = static_cast<std::size_t>(value);
    if (name == "nmea_epochs") s.epochs = static_cast<std::size_t>(value);
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) ++s.lines;
  return s;
}

}  // namespace suma::hwdrivers
