// `suma sim --pcap`: a simulated VLP-16 drive (and an HDL-64E one, below) as the sensor's UDP
// packets, read back by MRPT's CVelodyneScanner (suma's VelodyneSource): the same returns as the
// simulated scans, within the 2 mm range quantisation and the VLP-16's firing geometry (MRPT places
// laser id k of a firing sequence k x 2.304 us later, up to 0.125 deg on), with the simulation's
// times. MRPT 2.5.8 reads the first of the two firing sequences of each block only (see below).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "netns.hpp"
#include "suma/hwdrivers/velodyne_source.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/sim/lidar_model.hpp"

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

/// Every rotation and fix MRPT's driver gives for the capture, until it is exhausted.
void readCapture(suma::hwdrivers::VelodyneSource& source, std::vector<suma::Scan>& read,
                 std::vector<suma::GnssFix>& fixes) {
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
  readCapture(source, read, fixes);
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

namespace {

/// The row (0: the highest) of the simulated HDL-64E beam nearest to elevation `el_deg`.
int hdl64Row(double el_deg, const std::vector<double>& elev) {
  int best = 0;
  for (int r = 1; r < static_cast<int>(elev.size()); ++r)
    if (std::abs(elev[static_cast<std::size_t>(r)] - el_deg) <
        std::abs(elev[static_cast<std::size_t>(best)] - el_deg))
      best = r;
  return best;
}

/// The laser id suma sim gives row r (decision 108): upper bank rows 0-31, lower bank 32-63,
/// row 2k of a bank its id k, row 2k+1 its id 16+k.
int hdl64Laser(int row) { return row / 32 * 32 + row % 2 * 16 + row % 32 / 2; }

}  // namespace

// The HDL-64E (--sensor kitti_hdl64): its S2/S3 packets (upper and lower bank blocks) and a db.xml of
// the simulated elevations (the unit's common offset included), read back by MRPT's CVelodyneScanner as an
// HDL64 with that calibration. Every point MRPT gives is a simulated return of the same beam and column:
// range within the 2 mm quantum's half (plus float rounding), azimuth within the 0.01 deg rounding of the
// block's rotation (0.005 deg) and MRPT's lookup table (up to 0.01 deg, see below); MRPT 2.5.8 decodes 16 of
// each block's 32 returns: lasers 0-15 and 32-47, the even rows. Measured, asserted exactly.
TEST(SimPcap, SimulatedHdl64DriveReadBackByMrptGivesTheDecodedHalfOfTheScans) {
  const fs::path work = fs::temp_directory_path() / ("suma_sim_pcap64_" + std::to_string(::getpid()));
  fs::remove_all(work);
  const std::string cmd = std::string(SUMA_BIN) + " sim --out " + work.string() +
                          " --sensor kitti_hdl64 --scans 3 --pcap " + (work / "drive.pcap").string() + " > " +
                          (work.string() + ".log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(fs::exists(work / "drive.pcap.db.xml"));
  EXPECT_NE(
      suma::test::readWholeFile(work.string() + ".log").find("1044 HDL-64E data packets, 3 position packets"),
      std::string::npos);

  suma::hwdrivers::VelodyneOptions o;
  o.model = "HDL64";
  o.pcap_file = (work / "drive.pcap").string();
  o.calibration_file = (work / "drive.pcap.db.xml").string();
  o.pcap_rate = 0.0;
  suma::hwdrivers::VelodyneSource source(o);
  std::vector<suma::Scan> read;
  std::vector<suma::GnssFix> fixes;
  readCapture(source, read, fixes);
  ASSERT_EQ(read.size(), 2u);  // the last sweep stays unread (MRPT returns it when the next one starts)
  EXPECT_EQ(fixes.size(), 3u);
  for (const auto& [name, value] : source.counters()) {
    if (name == "data_packets") {
      EXPECT_EQ(value, 2 * 348);  // 2083 columns, 6 per packet
    }
  }

  // The db.xml holds the table raised by the unit's common offset (decision 116): MRPT's points are
  // where suma's KITTI reader puts the simulated scans, the .bin points raised by that offset.
  const suma::sim::LidarModel hdl64 = suma::sim::LidarModel::preset("kitti_hdl64");
  std::vector<double> elev = hdl64.elevations_deg;
  for (double& e : elev) e += hdl64.elevation_bias_deg;
  const auto sequence = suma::io::openSource((work / "sequences/00").string());
  const double step = 360.0 / 2083.0;
  std::set<int> lasers;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const suma::Scan sim = sequence->read(i);
    EXPECT_NEAR(read[i].timestamp_s, 1577836800.0 + 0.1 * static_cast<double>(i), 1e-5);
    auto column = [&](const suma::Point& p) {  // the simulator's column (its centre: (c + 0.5) step - 180)
      const double az = std::fmod(360.0 - std::atan2(p.y, p.x) * 180.0 / M_PI, 360.0);
      return static_cast<int>(std::lround((az + 180.0) / step - 0.5)) % 2083;
    };
    auto elevation = [](const suma::Point& p) {
      return std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / M_PI;
    };
    std::map<std::pair<int, int>, suma::Point> expected;  // (row, column)
    for (const auto& p : sim.points) expected[{hdl64Row(elevation(p), elev), column(p)}] = p;
    std::size_t matched = 0, decodable = 0;
    double max_dr = 0.0, max_dpos = 0.0, max_del = 0.0, max_daz = 0.0;
    auto azimuth = [](const suma::Point& p) { return std::atan2(p.y, p.x) * 180.0 / M_PI; };
    for (const auto& p : read[i].points) {
      const int row = hdl64Row(elevation(p), elev);
      const auto it = expected.find({row, column(p)});
      ASSERT_NE(it, expected.end()) << "scan " << i << ": MRPT point at row " << row;
      lasers.insert(hdl64Laser(row));
      ++matched;
      const suma::Point& s = it->second;
      const double r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      const double rs = std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
      max_dr = std::max(max_dr, std::abs(r - rs));
      max_dpos = std::max(max_dpos, static_cast<double>(std::hypot(p.x - s.x, p.y - s.y, p.z - s.z)));
      double daz = std::abs(azimuth(p) - azimuth(s));
      max_daz = std::max(max_daz, std::min(daz, 360.0 - daz));
      max_del = std::max(max_del, std::abs(elevation(p) - elev[static_cast<std::size_t>(row)]));
    }
    for (const auto& [key, s] : expected) {
      const int id = hdl64Laser(key.first);
      const double rs = std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
      decodable += (id % 32 < 16) && rs >= 1.0 && rs < 119.99;  // MRPT's range limits: 1 m, 120 m
    }
    if (i == 0)
      std::cout << "scan 0: " << expected.size() << " simulated returns, " << decodable
                << " of lasers 0-15 and "
                << "32-47, " << matched << " read by MRPT; range within " << max_dr << " m, azimuth within "
                << max_daz << " deg, elevation within " << max_del << " deg, position within " << max_dpos
                << " m\n";
    EXPECT_GE(matched, decodable) << "scan " << i;
    EXPECT_GT(decodable, 40000u) << "scan " << i;
    EXPECT_LE(max_dr, 0.0011) << "scan " << i;  // 2 mm units: half a unit, plus float rounding
    // Azimuth: the block's rotation rounded to 0.01 deg (up to 0.005 deg), then MRPT's sin/cos
    // lookup table: 36000 entries from -180 to +180 deg, 360/35999 deg apart, entry k up to 0.01 deg
    // from k x 0.01 deg (0.005 deg straight ahead): 0.015 deg in all, 31 mm at 120 m. Elevation: the
    // db.xml's 6 decimals and float sin/cos.
    EXPECT_LE(max_daz, 0.0151) << "scan " << i;
    EXPECT_LE(max_del, 0.001) << "scan " << i;
    EXPECT_LE(max_dpos, 120.0 * 0.0151 * M_PI / 180.0 + 0.0011) << "scan " << i;
    ASSERT_EQ(read[i].time_offset_s.size(), read[i].points.size());
  }
  // What MRPT 2.5.8 decodes of an HDL-64E: SCANS_PER_FIRING = 16 returns of each 32-laser block.
  std::set<int> half;
  for (int k = 0; k < 16; ++k) half.insert({k, 32 + k});
  EXPECT_EQ(lasers, half)
      << "MRPT decodes another set of the 64 lasers than 0-15 and 32-47: docs/deployment.md, "
         "docs/simulator.md and decision 108 say what it decodes";
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(SimPcap, PcapOfASensorItCannotWriteIsAUsageError) {
  const fs::path work = fs::temp_directory_path() / ("suma_sim_pcap_os1_" + std::to_string(::getpid()));
  fs::remove_all(work);
  const std::string log = work.string() + ".log";
  const std::string cmd = std::string(SUMA_BIN) + " sim --out " + work.string() +
                          " --sensor os1_64 --scans 1 --pcap " + (work / "drive.pcap").string() + " > " +
                          log + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);  // usage
  EXPECT_NE(suma::test::readWholeFile(log).find(
                "--pcap writes VLP-16 or HDL-64E packets: it needs --sensor vlp16 or kitti_hdl64, "
                "not os1_64"),
            std::string::npos)
      << suma::test::readWholeFile(log);
  EXPECT_FALSE(fs::exists(work / "drive.pcap"));
  fs::remove_all(work);
  fs::remove(log);
}
