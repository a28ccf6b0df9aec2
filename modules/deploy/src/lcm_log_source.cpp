#include "suma/deploy/lcm_log_source.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <lcm/lcm-cpp.hpp>

#include "suma/core/errors.hpp"
#include "suma/ipc/gnss_codec.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"

namespace suma::deploy {

namespace {

std::int64_t bigEndian64(const std::uint8_t* b) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | b[k];
  return static_cast<std::int64_t>(v);
}

}  // namespace

bool isLcmLog(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char b[4] = {};
  return f.read(reinterpret_cast<char*>(b), 4) && b[0] == 0xED && b[1] == 0xA1 && b[2] == 0xDA &&
         b[3] == 0x01;
}

LcmLogSource::LcmLogSource(const std::string& path, const std::string& channel,
                           const std::string& gnss_channel)
    : path_(path), channel_(channel) {
  if (!isLcmLog(path)) throw InputError(path, -1, "not an LCM log (no event sync word at its start)");
  lcm::LogFile log(path, "r");
  if (!log.good()) throw InputError(path, -1, "cannot open the LCM log");
  for (;;) {
    const long offset = std::ftell(log.getFilePtr());
    const lcm::LogEvent* e = log.readNextEvent();
    if (e == nullptr) break;
    const auto* data = static_cast<const std::uint8_t*>(e->data);
    if (e->channel == channel_) {
      if (e->datalen < 24) continue;  // not even a header: read() would refuse it; not a scan
      offsets_.push_back(offset);
      times_.push_back(static_cast<double>(bigEndian64(data + 8)) * 1e-6);  // hash | utime | seq
    } else if (e->channel == gnss_channel) {
      const auto m = ipc::decode<gnss_t>(e->data, static_cast<std::size_t>(e->datalen));
      try {
        if (!m) throw InputError(gnss_channel, InputError::kNoFrame, "no gnss_t");
        fixes_.push_back(ipc::fromMessage(*m, gnss_channel));
        if (const auto T = ipc::sensorFromGnss(*m)) T_sensor_gnss_ = *T;
      } catch (const InputError&) {
        ++gnss_unusable_;  // counted in describe(); the georeferencing never sees it
      }
    }
  }
  if (offsets_.empty()) throw InputError(path, -1, "the LCM log holds no message on " + channel_);
  sensor_ = "velodyne";  // the label as recorded (scan 0's) where it decodes
  lcm::LogFile again(path, "r");
  std::fseek(again.getFilePtr(), offsets_[0], SEEK_SET);
  if (const lcm::LogEvent* e = again.readNextEvent()) {
    if (const auto m = ipc::decode<scan_t>(e->data, static_cast<std::size_t>(e->datalen)))
      sensor_ = m->sensor;
  }
}

LcmLogSource::~LcmLogSource() = default;

Scan LcmLogSource::read(std::size_t i) const {
  lcm::LogFile log(path_, "r");
  if (!log.good() || std::fseek(log.getFilePtr(), offsets_.at(i), SEEK_SET) != 0) {
    throw InputError(path_, static_cast<std::int64_t>(i), "cannot read the LCM log");
  }
  const lcm::LogEvent* e = log.readNextEvent();
  if (e == nullptr)
    throw InputError(path_, static_cast<std::int64_t>(i), "the LCM log ends inside this event");
  const auto m = ipc::decode<scan_t>(e->data, static_cast<std::size_t>(e->datalen));
  if (!m) throw InputError(path_, static_cast<std::int64_t>(i), "the event on " + channel_ + " is no scan_t");
  return ipc::fromMessage(*m, path_);
}

std::string LcmLogSource::describe() const {
  return "LCM log " + path_ + " (" + std::to_string(offsets_.size()) + " scans on " + channel_ + ", " +
         std::to_string(fixes_.size()) + " GNSS fixes" +
         (gnss_unusable_ > 0 ? ", " + std::to_string(gnss_unusable_) + " unusable GNSS messages skipped"
                             : "") +
         ")";
}

std::unique_ptr<io::ScanSource> openDriverSource(const std::string& path, const io::SourceOptions& options) {
  if (isLcmLog(path)) return std::make_unique<LcmLogSource>(path);
  return io::openSource(path, options);
}

}  // namespace suma::deploy
