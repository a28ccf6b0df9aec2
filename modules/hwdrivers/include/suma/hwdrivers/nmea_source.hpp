#pragma once
// NMEA 0183 GNSS receivers through MRPT's NMEA parser (mrpt::hwdrivers::CGPSInterface::parse_NMEA,
// the parser CGPSInterface runs on its serial port): from a serial port (MRPT's CSerialPort) or a
// log file, line by line. GGA and RMC sentences of the same UTC time are one epoch, one GnssFix
// (position, altitude, GGA quality, satellites, HDOP; RMC status and date). Sentences MRPT cannot
// parse (empty or malformed fields), bad checksums and unusable fixes (status V, quality 0, ...:
// geo::rejectReason) are rejected with their reason. No MRPT in this header.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "suma/io/live_source.hpp"

namespace suma::hwdrivers {

struct NmeaOptions {
  std::string file;         ///< a log of NMEA sentences (one per line; '#' comment lines skipped)
  std::string serial_port;  ///< or a serial port, e.g. /dev/ttyUSB0 (exactly one of the two)
  int baud = 4800;          ///< the NMEA 0183 default
};

/// Why a fix of a live source is not published: geo::rejectReason, except that a missing altitude
/// is no reason here (RMC-only receivers and Velodyne position packets have none; georeferencing
/// rejects such fixes later, counted as "empty altitude (NaN)").
std::optional<std::string> liveRejectReason(const GnssFix& fix);

class NmeaSource : public io::LiveSource {
 public:
  /// Opens the file or the port; throws InputError naming it.
  explicit NmeaSource(const NmeaOptions& options);
  ~NmeaSource() override;
  NmeaSource(const NmeaSource&) = delete;
  NmeaSource& operator=(const NmeaSource&) = delete;

  bool poll(std::vector<io::LiveEvent>& out) override;
  std::string describe() const override;
  bool canWait() const override;

  /// sentences, sentences_gga, sentences_rmc, sentences_other (parsed or not: MRPT knows GLL, VTG,
  /// ZDA, GSA too), epochs.
  std::vector<std::pair<std::string, std::int64_t>> counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What one NMEA log holds, read through NmeaSource (the figures of docs/georeferencing.md).
struct NmeaLogSummary {
  std::size_t lines = 0;
  std::size_t sentences = 0;  ///< lines starting with '$'
  std::size_t gga = 0, rmc = 0;
  std::size_t epochs = 0;                       ///< GGA / RMC times
  std::size_t fixes = 0;                        ///< published (usable) fixes
  std::size_t fixes_3d = 0;                     ///< of those, with an altitude (a GGA)
  std::map<std::string, std::size_t> rejected;  ///< by reason
  std::vector<GnssFix> usable;
};
NmeaLogSummary summarizeNmeaLog(const std::string& path);

}  // namespace suma::hwdrivers
