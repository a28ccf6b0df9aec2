// `suma sim --pcap`: a simulated VLP-16 drive as the sensor's UDP packets, read back by MRPT's
// CVelodyneScanner (suma's VelodyneSource): the same returns as the simulated scans, within the
// 2 mm range quantisation and the VLP-16's firing geometry (MRPT places laser id k of a firing
// sequence k x 2.304 us later, up to 0.125 deg on), with the simulation's times. MRPT 2.5.8 reads
// the first of the two firing sequences of each block only (see below).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "suma/hwdrivers/velodyne_source.hpp"
#include "suma/io/kitti_bin.hpp"

namespace {

namespace fs = std::filesystem;

struct Beam {
  int row;        ///< 0: +15 deg ... 15: -15 deg
  double az_deg;  ///< clockwise from forward, [0, 360)
  double range_m;
};

Beam beamOf(const suma::Point& p) {
  const double x = p.x, y = p.y, z = p.z;
  const double xy = std::hypot(x, y);
  Beam b;
  b.row = static_cast<int>(std::lround((15.0 - std::atan2(z, xy) * 180.0 / M_PI) / 2.0));
  b.az_deg = std::fmod(360.0 - std::atan2(y, x) * 180.0 / M_PI, 360.0);
  b.range_m = std::sqrt(xy * xy + z * z);
  return b;
}

}  // namespace

TEST(SimPcap, SimulatedVlp16DriveReadBackByMrptMatchesTheSimulatedScans) {
  const fs::path work = fs::temp_directory_path() / ("suma_sim_pcap_" + std::to_string(::getpid()));
  fs::remove_all(work);
  const std::string cmd = std::string(SUMA_BIN) + " sim --out " + work.string() +
                          " --sensor vlp16 --scans 6 --motion-distortion --pcap " +
                          (work / "drive.pcap").string() + " > " + (work.string() + ".log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  suma::hwdrivers::VelodyneOptions o;
  o.pcap_file = (work / "drive.pcap").string();
  o.pcap_rate = 0.0;
  suma::hwdrivers::VelodyneSource source(o);
  std::vector<suma::Scan> read;
  std::vector<suma::GnssFix> fixes;
  std::vector<suma::io::LiveEvent> ev;
  while (true) {
    ev.clear();
    const bool more = source.poll(ev);
    for (auto& e : ev) {
      if (e.kind == suma::io::LiveEvent::Kind::kScan) read.push_back(std::move(e.scan));
      if (e.kind == suma::io::LiveEvent::Kind::kFix) fixes.push_back(e.fix);
    }
    if (!more) break;
  }
  // MRPT returns a rotation when the next one starts: the last sweep of a capture stays unread.
  ASSERT_EQ(read.size(), 5u);
  EXPECT_EQ(fixes.size(), 6u);
  for (std::size_t i = 0; i < read.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.bin", i);
    const suma::Scan sim = suma::io::readKittiBin((work / "sequences/00/velodyne" / name).string());
    // Scan time: the simulation's (0.1 s apart) on the capture's clock (2020-01-01 UTC).
    EXPECT_NEAR(read[i].timestamp_s, 1577836800.0 + 0.1 * static_cast<double>(i), 1e-5);
    // Key: (row, sequence); MRPT's azimuth of laser id k is the sequence's + k x 0.4 deg x 2.304 / 110.592.
    std::map<std::pair<int, int>, Beam> expected;
    for (const auto& p : sim.points) {
      const Beam b = beamOf(p);
      if (b.range_m < 1.0) continue;  // MRPT's minimum range
      expected[{b.row, static_cast<int>(std::lround((b.az_deg - 0.1) / 0.2)) % 1800}] = b;
    }
    std::size_t matched = 0;
    double max_dr = 0.0, max_daz = 0.0;
    for (const auto& p : read[i].points) {
      const Beam b = beamOf(p);
      const int e = 15 - 2 * b.row, laser = e < 0 ? e + 15 : e;
      const double firing = laser * 0.4 * 2.304 / 110.592;  // MRPT's per-laser azimuth offset, deg
      const int seq = static_cast<int>(std::lround((b.az_deg - firing - 0.1) / 0.2)) % 1800;
      const auto it = expected.find({b.row, seq});
      ASSERT_NE(it, expected.end()) << "scan " << i << ": MRPT point at row " << b.row << " az " << b.az_deg;
      ++matched;
      max_dr = std::max(max_dr, std::abs(b.range_m - it->second.range_m));
      double daz = std::abs(b.az_deg - firing - it->second.az_deg);
      daz = std::min(daz, 360.0 - daz);
      max_daz = std::max(max_daz, daz);
    }
    // MRPT 2.5.8 decodes 16 of the 32 returns of a block (CObservationVelodyneScan::SCANS_PER_FIRING
    // = 16): a VLP-16's second firing sequence, every odd sequence, is not in its points. Every
    // return of the even sequences is.
    std::size_t even = 0;
    for (const auto& [key, b] : expected) even += key.second % 2 == 0;
    EXPECT_GE(matched, even) << "scan " << i;
    EXPECT_GT(even, 10000u) << "scan " << i;
    if (i == 0)
      std::cout << "scan 0: " << expected.size() << " simulated returns, " << even << " in even sequences, "
                << matched << " read by MRPT; range within " << max_dr << " m, azimuth within " << max_daz
                << " deg of the firing geometry\n";
    EXPECT_LE(max_dr, 0.0011) << "scan " << i;  // 2 mm units: half a unit, plus float rounding
    EXPECT_LE(max_daz, 0.02) << "scan " << i;   // MRPT rounds azimuths to 0.01 deg, its LUT too
    ASSERT_EQ(read[i].time_offset_s.size(), read[i].points.size());
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
