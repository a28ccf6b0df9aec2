// NMEA receivers through MRPT's parser (NmeaSource): the 50 real receiver logs of gpsd's test suite
// and its malformed "fuzzy" cases, and hand-made sentences for each reason a fix is rejected.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/hwdrivers/nmea_source.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;
using suma::hwdrivers::NmeaLogSummary;
using suma::hwdrivers::summarizeNmeaLog;

/// A log of `lines` in a fresh temporary file.
std::string writeLog(const std::string& name, const std::string& lines) {
  const fs::path p = fs::temp_directory_path() / ("suma_nmea_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << lines;
  return p.string();
}

std::size_t rejected(const NmeaLogSummary& s, const std::string& reason) {
  const auto it = s.rejected.find(reason);
  return it == s.rejected.end() ? 0 : it->second;
}

}  // namespace

TEST(Nmea, GgaAndRmcOfOneTimeAreOneFixWithQualityHdopStatusAndDate) {
  // gpsd's nmea-rtk.log, first epoch: RTK float (5), 10 satellites, HDOP 0.9.
  const auto path = writeLog(
      "good.log",
      "# a "
      "comment\n$GPGGA,132820.60,4134.49821229,N,09345.03351845,W,5,10,0.9,278.020,M,-31.442,M,7.6,0133*79\n$"
      "GPRMC,132820.60,A,4134.49821229,N,09345.03351845,W,3.252,92.308,180320,11.5985,E,D*1A\n");
  const auto s = summarizeNmeaLog(path);
  EXPECT_EQ(s.sentences, 2u);
  EXPECT_EQ(s.epochs, 1u);
  ASSERT_EQ(s.fixes, 1u) << (s.rejected.empty() ? "" : s.rejected.begin()->first);
  const auto& f = s.usable[0];
  EXPECT_NEAR(f.latitude_deg, 41.0 + 34.49821229 / 60.0, 1e-9);
  EXPECT_NEAR(f.longitude_deg, -(93.0 + 45.03351845 / 60.0), 1e-9);
  EXPECT_DOUBLE_EQ(f.altitude_m, 278.020);
  EXPECT_EQ(f.quality, 5);
  EXPECT_EQ(f.num_satellites, 10);
  EXPECT_FLOAT_EQ(static_cast<float>(f.hdop), 0.9f);
  EXPECT_EQ(f.nmea_status, 'A');
  EXPECT_NEAR(f.timestamp_s, 1584538100.6, 1e-3);  // 2020-03-18 13:28:20.6 UTC
  fs::remove(path);
}

TEST(Nmea, EachInvalidFixIsRejectedWithItsReason) {
  const auto path =
      writeLog("bad.log",
               // status V (a receiver's warning), an otherwise complete sentence
               "$GPRMC,120000.00,V,4134.49821229,N,09345.03351845,W,0.0,0.0,180320,,,N*54\n"
               // quality 0 (no fix) with a position
               "$GPGGA,120001.00,4134.49821229,N,09345.03351845,W,0,00,99.9,278.0,M,-31.4,M,,*69\n"
               // empty fields: a receiver without a fix
               "$GPGGA,120002.00,,,,,0,00,99.99,,,,,,*67\n"
               "$GPRMC,120002.00,V,,,,,,,180320,,,N*74\n"
               // a bad checksum
               "$GPGGA,120003.00,4134.49821229,N,09345.03351845,W,1,08,1.0,278.0,M,-31.4,M,,*00\n"
               // dead reckoning
               "$GPGGA,120004.00,4134.49821229,N,09345.03351845,W,6,08,1.0,278.0,M,-31.4,M,,*5A\n");
  const auto s = summarizeNmeaLog(path);
  EXPECT_EQ(s.fixes, 0u);
  EXPECT_EQ(rejected(s, "status V (receiver warning)"), 1u);
  EXPECT_EQ(rejected(s, "quality 0 (no fix)"), 1u);
  EXPECT_EQ(rejected(s, "GGA: empty or malformed fields (MRPT's parser refused it)"), 1u);
  EXPECT_EQ(rejected(s, "RMC: empty or malformed fields (MRPT's parser refused it)"), 1u);
  EXPECT_EQ(rejected(s, "GGA: bad checksum"), 1u);
  EXPECT_EQ(rejected(s, "quality 6 (dead reckoning)"), 1u);
  fs::remove(path);
}

TEST(Nmea, MissingLogIsRefusedNamingIt) {
  try {
    summarizeNmeaLog("/nonexistent/receiver.log");
    FAIL() << "accepted";
  } catch (const suma::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/receiver.log"), std::string::npos);
  }
}

TEST(Nmea, AllFiftyRealReceiverLogsParseAndTheFuzzyCasesAreRejectedNotCrashed) {
  SUMA_REQUIRE_CAPTURE(any, "nmea/nmea-rtk.log");
  const fs::path dir = fs::path(any).parent_path();
  std::set<fs::path> logs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".log") logs.insert(e.path());
  ASSERT_EQ(logs.size(), 50u);  // 49 receivers and the fuzzy cases
  std::size_t fixes = 0, fixes_3d = 0, rejects = 0, logs_with_fixes = 0;
  std::map<std::string, std::size_t> by_reason;
  std::cout << "log | lines | GGA | RMC | epochs | fixes | 3D | rejected (reason: count)\n";
  for (const auto& p : logs) {
    NmeaLogSummary s;
    ASSERT_NO_THROW(s = summarizeNmeaLog(p.string())) << p;
    EXPECT_GT(s.sentences, 0u) << p;
    EXPECT_GT(s.gga + s.rmc, 0u) << p;
    std::string why;
    std::size_t r = 0;
    for (const auto& [reason, n] : s.rejected) {
      why += (why.empty() ? "" : "; ") + reason + ": " + std::to_string(n);
      by_reason[reason] += n;
      r += n;
    }
    std::cout << p.filename().string() << " | " << s.lines << " | " << s.gga << " | " << s.rmc << " | "
              << s.epochs << " | " << s.fixes << " | " << s.fixes_3d << " | " << why << "\n";
    // Every epoch ends as a fix or a rejection; every published fix passes the screening.
    EXPECT_LE(s.fixes, s.epochs) << p;
    for (const auto& f : s.usable) {
      EXPECT_TRUE(std::abs(f.latitude_deg) <= 90.0 && std::abs(f.longitude_deg) <= 180.0) << p;
      EXPECT_NE(f.nmea_status, 'V') << p;
      EXPECT_NE(f.quality, 0) << p;
    }
    fixes += s.fixes;
    fixes_3d += s.fixes_3d;
    rejects += r;
    if (s.fixes > 0) ++logs_with_fixes;
    if (p.filename() == "nmea-fuzzy-cases.log") {
      // Sentences whose arithmetic trips parsers (8 decimals of minutes): each one a fix, its digits kept.
      EXPECT_EQ(s.fixes + r, s.epochs);
      ASSERT_FALSE(s.usable.empty());
      EXPECT_NEAR(s.usable[0].latitude_deg, 41.0 + 34.49821229 / 60.0, 1e-10);
      EXPECT_NEAR(s.usable[0].longitude_deg, -(93.0 + 45.03351845 / 60.0), 1e-10);
    }
    if (p.filename() == "nmea-rtk.log") {  // Trimble RTK: fixed (4) and float (5) solutions
      std::size_t rtk = 0;
      for (const auto& f : s.usable) rtk += f.quality == 4 || f.quality == 5;
      EXPECT_GE(rtk, 15u);  // 18: the rest of its fixes are DGPS (2)
    }
  }
  std::cout << "total: " << fixes << " fixes (" << fixes_3d << " with altitude) in " << logs_with_fixes
            << " logs, " << rejects << " rejected:";
  for (const auto& [reason, n] : by_reason) std::cout << " " << reason << " " << n << ";";
  std::cout << "\n";
  EXPECT_GE(logs_with_fixes, 45u);
  EXPECT_GT(fixes, 1500u);
  EXPECT_GT(rejects, 0u);
}
