// MRPT's CVelodyneScanner through suma's VelodyneSource on the real captures (a VLP-16 with GPRMC
// position packets, an HDL-32E, a one-rotation VLP-16), and the ways a capture can be wrong.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/hwdrivers/velodyne_source.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;
using suma::io::LiveEvent;

struct Read {
  std::vector<suma::Scan> scans;
  std::vector<suma::GnssFix> fixes;
  std::vector<std::string> rejected;
  std::vector<std::pair<std::string, std::int64_t>> counters;
};

Read readAll(const suma::hwdrivers::VelodyneOptions& o) {
  suma::hwdrivers::VelodyneSource source(o);
  Read r;
  std::vector<LiveEvent> events;
  for (int guard = 0; guard < 100000; ++guard) {
    events.clear();
    const bool more = source.poll(events);
    for (auto& e : events) {
      if (e.kind == LiveEvent::Kind::kScan) r.scans.push_back(std::move(e.scan));
      if (e.kind == LiveEvent::Kind::kFix) r.fixes.push_back(e.fix);
      if (e.kind == LiveEvent::Kind::kRejectedFix) r.rejected.push_back(e.reason);
    }
    if (!more) break;
  }
  r.counters = source.counters();
  return r;
}

std::int64_t counter(const Read& r, const std::string& name) {
  for (const auto& [n, v] : r.counters)
    if (n == name) return v;
  return -1;
}

/// Every point within the sensor's range, with a time inside its rotation (0.1 s at 600 rpm).
void checkScan(const suma::Scan& s, double max_range_m, std::size_t min_points, std::size_t max_points) {
  EXPECT_GE(s.points.size(), min_points);
  EXPECT_LE(s.points.size(), max_points);
  ASSERT_EQ(s.time_offset_s.size(), s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    ASSERT_TRUE(r >= 0.9 && r <= max_range_m) << "point " << i << " at " << r << " m";
    ASSERT_TRUE(p.intensity >= 0.0f && p.intensity <= 1.0f);
    ASSERT_TRUE(s.time_offset_s[i] >= 0.0f && s.time_offset_s[i] < 0.12f) << s.time_offset_s[i];
  }
}

}  // namespace

TEST(VelodynePcap, RealVlp16CaptureGivesFullRotationsAndItsGprmcFixes) {
  SUMA_REQUIRE_CAPTURE(pcap, "velodyne/sample_velodyne_vlp16_gps.pcap");
  suma::hwdrivers::VelodyneOptions o;
  o.pcap_file = pcap;
  o.pcap_rate = 0.0;
  const Read r = readAll(o);
  // 293 data packets: a partial first rotation (51 packets, dropped), three whole ones (75-76), and
  // an unfinished last one (MRPT never returns it).
  ASSERT_EQ(r.scans.size(), 3u);
  EXPECT_EQ(counter(r, "velodyne_first_rotation_dropped"), 1);
  EXPECT_EQ(counter(r, "velodyne_data_packets"), 226);
  for (const auto& s : r.scans) checkScan(s, 120.0, 6000, 30000);  // 16 x ~900 firings, minus no-returns
  // Stamped with the GPS time of the position packets' $GPRMC (2016-01-21 08:18:02 UTC), 0.1 s apart.
  for (std::size_t i = 0; i < r.scans.size(); ++i) {
    EXPECT_NEAR(r.scans[i].timestamp_s, 1453364282.0 + 0.4 + 0.1 * static_cast<double>(i), 0.11) << i;
    if (i > 0) {
      EXPECT_NEAR(r.scans[i].timestamp_s - r.scans[i - 1].timestamp_s, 0.1, 0.01);
    }
  }
  EXPECT_EQ(counter(r, "velodyne_position_packets"), 57);
  ASSERT_EQ(r.fixes.size(), 57u);
  EXPECT_TRUE(r.rejected.empty());
  for (const auto& f : r.fixes) {
    EXPECT_NEAR(f.latitude_deg, 36.82913093, 1e-7);
    EXPECT_NEAR(f.longitude_deg, -2.40757155, 1e-7);
    EXPECT_TRUE(std::isnan(f.altitude_m));  // RMC has no altitude
    EXPECT_EQ(f.nmea_status, 'A');
    EXPECT_NEAR(f.timestamp_s, 1453364282.0, 1e-6);
  }
}

TEST(VelodynePcap, RealHdl32CaptureGivesTwoWholeRotations) {
  SUMA_REQUIRE_CAPTURE(pcap, "velodyne/sample_velodyne_hdl32.pcap");
  suma::hwdrivers::VelodyneOptions o;
  o.pcap_file = pcap;
  o.model = "HDL32";
  o.pcap_rate = 0.0;
  const Read r = readAll(o);
  // 500 packets: 77 (partial, dropped) + 200 + 200 + 23 unfinished.
  ASSERT_EQ(r.scans.size(), 2u);
  EXPECT_EQ(counter(r, "velodyne_first_rotation_dropped"), 1);
  for (const auto& s : r.scans) {
    checkScan(s, 100.0, 20000, 70000);  // the HDL-32E's reach: 80-100 m
    // The HDL-32E's calibration (its lowest laser at -30.67 deg), and MRPT 2.5.8's decoding of 16 of
    // a block's 32 returns: laser ids 0-15 only, elevations -30.67 .. 0 deg (docs/deployment.md).
    double lo = 90.0, hi = -90.0;
    for (const auto& p : s.points) {
      const double el = std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / M_PI;
      lo = std::min(lo, el);
      hi = std::max(hi, el);
    }
    EXPECT_LT(lo, -29.0);
    EXPECT_GT(lo, -32.0);
    EXPECT_LT(hi, 1.0);
  }
  EXPECT_TRUE(r.fixes.empty());
  EXPECT_TRUE(r.rejected.empty());
}

TEST(VelodynePcap, ShortCaptureAndPositionPacketsWithoutNmeaAreCountedNotPublished) {
  SUMA_REQUIRE_CAPTURE(pcap, "velodyne/rust_lidar_utils_vlp16.pcap");
  suma::hwdrivers::VelodyneOptions o;
  o.pcap_file = pcap;
  o.pcap_rate = 0.0;
  const Read r = readAll(o);
  EXPECT_TRUE(r.scans.empty());  // 84 packets: one partial rotation and an unfinished one
  EXPECT_EQ(counter(r, "velodyne_first_rotation_dropped"), 1);
  EXPECT_TRUE(r.fixes.empty());
  ASSERT_EQ(r.rejected.size(), 16u);
  EXPECT_EQ(r.rejected.front(), "position packet without a $GPRMC that MRPT parses (none, or empty fields)");
}

TEST(VelodynePcap, PacingFollowsTheRate) {
  SUMA_REQUIRE_CAPTURE(pcap, "velodyne/sample_velodyne_vlp16_gps.pcap");
  suma::hwdrivers::VelodyneOptions o;
  o.pcap_file = pcap;
  o.pcap_rate = 2.0;  // one rotation per 50 ms (MRPT's delay after each)
  const auto t0 = std::chrono::steady_clock::now();
  const Read r = readAll(o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.scans.size(), 3u);
  EXPECT_GE(s, 4 * 0.05);  // four rotations returned by MRPT, each followed by its delay
}

TEST(VelodynePcap, BadFilesAreRefusedNamingThem) {
  const fs::path dir = fs::temp_directory_path() / ("suma_velodyne_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  suma::hwdrivers::VelodyneOptions o;
  o.pcap_rate = 0.0;
  const auto refused = [&](const fs::path& file, const std::string& words) {
    o.pcap_file = file.string();
    try {
      readAll(o);
      ADD_FAILURE() << file << " was accepted";
    } catch (const suma::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  };
  refused(dir / "missing.pcap", "refused");
  { std::ofstream(dir / "text.pcap") << "this is not a capture\n"; }
  refused(dir / "text.pcap", "refused");
  {  // a valid pcap with one UDP datagram to port 9999: no Velodyne packet in it
    std::ofstream f(dir / "other.pcap", std::ios::binary);
    const unsigned char header[24] = {0xd4, 0xc3, 0xb2, 0xa1, 2,    0,    4, 0, 0, 0, 0, 0,
                                      0,    0,    0,    0,    0xff, 0xff, 0, 0, 1, 0, 0, 0};
    f.write(reinterpret_cast<const char*>(header), 24);
    unsigned char rec[16 + 50] = {};
    rec[8] = rec[12] = 50;
    unsigned char* p = rec + 16;
    p[12] = 0x08;
    p[14] = 0x45;
    p[23] = 17;
    p[36] = 0x27;  // destination port 9999
    p[37] = 0x0f;
    p[39] = 16;
    f.write(reinterpret_cast<const char*>(rec), sizeof(rec));
  }
  refused(dir / "other.pcap", "no Velodyne packets");
  o.pcap_file.clear();
  o.model = "HDL99";
  EXPECT_THROW(suma::hwdrivers::VelodyneSource{o}, suma::ConfigError);
  fs::remove_all(dir);
}
