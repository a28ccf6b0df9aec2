#pragma once
// One input of the NMEA fuzz target (tests/fuzz/fuzz_nmea.cpp), shared with the regression test
// (tests/fuzz/test_regressions.cpp): the bytes are an NMEA log, read by the live driver's source
// (hwdrivers::NmeaSource through hwdrivers::summarizeNmeaLog: suma's line reading, checksum check,
// GGA + RMC epochs and dates, MRPT's CGPSInterface::parse_NMEA per sentence, the screening of
// geo::rejectReason). A serial port's bytes take the same path (Epochs::feed) line by line. Besides a
// crash, a hang, a sanitizer report or an exception that is not a suma::Error, a finding is a fix
// published as usable that is not: a latitude or longitude out of range or not finite, a time that is
// not finite, a fix that liveRejectReason refuses, or counters that do not add up.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <unistd.h>

#include "suma/core/errors.hpp"
#include "suma/hwdrivers/nmea_source.hpp"

namespace suma::fuzz {

inline int fuzzNmeaInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = [] {
    const char* dir = std::getenv("SUMA_FUZZ_TMP");
    return std::string(dir ? dir : "/tmp") + "/suma_fuzz_nmea_" + std::to_string(::getpid()) + ".log";
  }();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  const auto bug = [](const char* what, const GnssFix& fix) {
    std::fprintf(stderr, "NMEA: %s (t %.17g lat %.17g lon %.17g alt %.17g quality %d status %d)\n", what,
                 fix.timestamp_s, fix.latitude_deg, fix.longitude_deg, fix.altitude_m, fix.quality,
                 fix.nmea_status);
    std::abort();
  };
  try {
    const hwdrivers::NmeaLogSummary s = hwdrivers::summarizeNmeaLog(path);
    for (const GnssFix& fix : s.usable) {
      if (!std::isfinite(fix.timestamp_s)) bug("a usable fix without a finite time", fix);
      if (!(std::abs(fix.latitude_deg) <= 90.0) || !(std::abs(fix.longitude_deg) <= 180.0))
        bug("a usable fix with a latitude or longitude out of range", fix);
      if (hwdrivers::liveRejectReason(fix)) bug("a usable fix that liveRejectReason refuses", fix);
    }
    std::size_t rejected = 0;
    for (const auto& [reason, n] : s.rejected) {
      if (reason.empty()) {
        std::fprintf(stderr, "NMEA: a fix rejected without a reason\n");
        std::abort();
      }
      rejected += n;
    }
    if (s.usable.size() != s.fixes || s.fixes_3d > s.fixes || s.gga + s.rmc > s.sentences ||
        s.sentences > s.lines || s.fixes > s.epochs || s.fixes + rejected > s.epochs + s.gga + s.rmc) {
      std::fprintf(stderr,
                   "NMEA: counters do not add up: %zu lines, %zu sentences, %zu GGA, %zu RMC, %zu epochs, "
                   "%zu fixes (%zu 3D, %zu kept), %zu rejected\n",
                   s.lines, s.sentences, s.gga, s.rmc, s.epochs, s.fixes, s.fixes_3d, s.usable.size(),
                   rejected);
      std::abort();
    }
  } catch (const suma::Error&) {
    // refused with a typed, named error
  } catch (const std::exception& e) {
    std::fprintf(stderr, "untyped exception from the NMEA source: %s\n", e.what());
    std::remove(path.c_str());
    std::abort();
  }
  std::remove(path.c_str());
  return 0;
}

}  // namespace suma::fuzz
