// `suma driver` with live sources as a real process (it executes suma-hwdriver) inside a private
// network namespace: the real VLP-16 capture through MRPT's pcap reader, and the same capture
// replayed onto UDP port 2368 / 8308 as the sensor sends it (the replayer resends payloads with the
// capture's timing; the reading is MRPT's CVelodyneScanner), scans and fixes received over udpm.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <pty.h>
#include <signal.h>

#include "netns.hpp"
#include "pcap_replay.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/eval/ate.hpp"
#include "suma/gnss_t.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "suma/scan_t.hpp"
#include "suma/status_t.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;
const char* kUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

using suma::test::spawn;
using suma::test::waitExit;

/// Everything the driver publishes, received in a thread of its own.
struct Listener {
  std::mutex mutex;
  std::vector<suma::scan_t> scans;
  std::vector<suma::gnss_t> fixes;
  bool driver_status = false;
  void onScan(const lcm::ReceiveBuffer*, const std::string&, const suma::scan_t* m) {
    std::lock_guard<std::mutex> lock(mutex);
    scans.push_back(*m);
  }
  void onGnss(const lcm::ReceiveBuffer*, const std::string&, const suma::gnss_t* m) {
    std::lock_guard<std::mutex> lock(mutex);
    fixes.push_back(*m);
  }
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const suma::status_t* m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m->process == "driver") driver_status = true;
  }
};

class Bus {
 public:
  Bus() : lcm_(kUrl) {
    lcm_.subscribe(suma::ipc::kScanChannel, &Listener::onScan, &listener);
    lcm_.subscribe("SUMA_GNSS", &Listener::onGnss, &listener);
    lcm_.subscribe("SUMA_STATUS", &Listener::onStatus, &listener);
    thread_ = std::thread([this] {
      while (!done_) lcm_.handleTimeout(20);
    });
  }
  ~Bus() {
    done_ = true;
    thread_.join();
  }
  bool good() { return lcm_.good(); }
  Listener listener;

 private:
  lcm::LCM lcm_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

/// A config overlay that deskews (by azimuth: the KITTI layout keeps no per-point times), for
/// `suma run` on a drive simulated with motion distortion (decision 113).
std::string deskewOnOverlay(const fs::path& dir) {
  const fs::path p = dir / "deskew_on.yaml";
  std::ofstream(p) << "odometry:\n  deskew: on\n";
  return p.string();
}

/// The ground truth (one pose per scan, scan i at `t0` + 0.1 i s) at the estimate's pose times: a
/// deskewed pose is at its sweep's middle.
suma::Trajectory truthAtTimes(suma::Trajectory gt, double t0, const suma::Trajectory& est) {
  for (std::size_t i = 0; i < gt.size(); ++i) gt[i].timestamp_s = t0 + 0.1 * static_cast<double>(i);
  std::vector<double> times;
  for (const auto& p : est) times.push_back(p.timestamp_s);
  return suma::posesAtTimes(gt, times);
}

bool sameScan(const suma::scan_t& a, const suma::scan_t& b) {
  return a.num_points == b.num_points && a.xyz == b.xyz;
}

void checkPlausible(const suma::scan_t& s) {
  EXPECT_GE(s.num_points, 6000);
  EXPECT_LE(s.num_points, 30000);
  EXPECT_EQ(s.num_time_offsets, s.num_points);
  EXPECT_EQ(s.sensor, "velodyne");
}

}  // namespace

TEST(LiveDriver, VelodynePcapAndTheSameCaptureReplayedOverUdpArePublishedOverUdpm) {
  SUMA_REQUIRE_CAPTURE(pcap, "velodyne/sample_velodyne_vlp16_gps.pcap");
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the live driver test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_live_driver_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);

  // 1. The capture through MRPT's pcap reader.
  std::vector<suma::scan_t> from_pcap;
  {
    Bus bus;
    ASSERT_TRUE(bus.good());
    const pid_t d = spawn(
        {SUMA_BIN, "driver", "--velodyne-pcap", pcap, "--rate", "1", "--lcm", kUrl, "--end-timeout", "0.5"},
        work / "pcap.log");
    ASSERT_EQ(waitExit(d, 60), 0) << suma::test::readWholeFile(work / "pcap.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::lock_guard<std::mutex> lock(bus.listener.mutex);
    from_pcap = bus.listener.scans;
    ASSERT_EQ(from_pcap.size(), 3u) << suma::test::readWholeFile(work / "pcap.log");
    for (std::size_t i = 0; i < from_pcap.size(); ++i) {
      checkPlausible(from_pcap[i]);
      EXPECT_EQ(from_pcap[i].seq, static_cast<std::int64_t>(i));
    }
    ASSERT_EQ(bus.listener.fixes.size(), 57u);
    EXPECT_NEAR(bus.listener.fixes[0].latitude_deg, 36.82913093, 1e-7);
    EXPECT_NEAR(bus.listener.fixes[0].longitude_deg, -2.40757155, 1e-7);
    EXPECT_TRUE(std::isnan(bus.listener.fixes[0].altitude_m));
    EXPECT_TRUE(bus.listener.driver_status);
  }

  // 2. The same packets on the wire: the driver listens on UDP 2368 / 8308; the capture is replayed
  // twice at half its own timing (0.78 s each: MRPT's receive loop keeps up with ~1000 packets/s on
  // an idle machine, and a test machine is not idle).
  {
    Bus bus;
    const pid_t d = spawn({SUMA_BIN, "driver", "--velodyne-udp", "2368", "--lcm", kUrl}, work / "udp.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // bound (MRPT's start) before sending
    for (int k = 0; k < 2; ++k) {
      const auto r = suma::test::replayPcap(pcap, 0.5);
      ASSERT_TRUE(r.error.empty()) << r.error;
      EXPECT_EQ(r.sent, 350u);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ::kill(d, SIGINT);  // a live source never ends: the driver stops on a signal and announces the end
    ASSERT_EQ(waitExit(d, 30), 0) << suma::test::readWholeFile(work / "udp.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::lock_guard<std::mutex> lock(bus.listener.mutex);
    const auto& scans = bus.listener.scans;
    // 2 x 293 data packets: 2 x 3 whole rotations and the one across the two replays, the first
    // partial one dropped; a packet lost on a loaded machine costs at most the rotations it is in.
    EXPECT_GE(scans.size(), 4u) << suma::test::readWholeFile(work / "udp.log");
    EXPECT_LE(scans.size(), 8u);
    for (const auto& s : scans) EXPECT_GT(s.num_points, 1000);
    // MRPT decodes the same packets to the same points, whichever way they came.
    std::size_t identical = 0;
    for (const auto& p : from_pcap) {
      identical +=
          std::any_of(scans.begin(), scans.end(), [&](const suma::scan_t& s) { return sameScan(s, p); });
    }
    EXPECT_GE(identical, 1u) << "of the capture's 3 rotations, found over UDP bit for bit";
    std::cout << "over UDP: " << scans.size() << " scans, " << identical
              << " of the capture's 3 rotations bit for bit, " << bus.listener.fixes.size() << " fixes\n";
    EXPECT_GE(bus.listener.fixes.size(), 80u);  // of 2 x 57 position packets
    for (const auto& f : bus.listener.fixes) EXPECT_NEAR(f.latitude_deg, 36.82913093, 1e-7);
  }
  const std::string log = suma::test::readWholeFile(work / "udp.log");
  EXPECT_NE(log.find("UDP ports 2368 / 8308"), std::string::npos) << log;
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(LiveDriver, BadLiveOptionsAndFilesAreClearErrors) {
  const fs::path work = fs::temp_directory_path() / ("suma_live_bad_" + std::to_string(::getpid()));
  fs::create_directories(work);
  const auto run = [&](const std::vector<std::string>& args) {
    std::vector<std::string> a{SUMA_BIN, "driver"};
    a.insert(a.end(), args.begin(), args.end());
    const int rc = waitExit(spawn(a, work / "bad.log"), 30);
    return std::make_pair(rc, suma::test::readWholeFile(work / "bad.log"));
  };
  auto [rc, out] = run({"--velodyne-pcap", "/nonexistent/capture.pcap", "--lcm", "memq://"});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("/nonexistent/capture.pcap"), std::string::npos) << out;
  std::tie(rc, out) = run({"--velodyne-udp", "2368", "--lossless", "--lcm", "memq://"});
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--lossless needs a source that can wait"), std::string::npos) << out;
  std::tie(rc, out) = run({"--nmea-file", "/nonexistent/receiver.log", "--lcm", "memq://"});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("/nonexistent/receiver.log"), std::string::npos) << out;
  std::tie(rc, out) = run({"--help"});
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("--velodyne-udp PORT"), std::string::npos) << out;
  fs::remove_all(work);
}

TEST(LiveDriver, NmeaReceiverOnASerialPortIsPublishedFixByFix) {
  SUMA_REQUIRE_CAPTURE(log_path, "nmea/nmea-rtk.log");
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the live driver test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_live_serial_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  // A pseudo-terminal stands for the receiver's serial port: the test writes the Trimble RTK
  // receiver's log into its master side, at 20 epochs per second.
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  Bus bus;
  const pid_t d = spawn({SUMA_BIN, "driver", "--nmea-serial", name, "--nmea-baud", "115200", "--lcm", kUrl},
                        work / "serial.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::string text = suma::test::readWholeFile(log_path);
  std::size_t lines = 0, from = 0;
  for (std::size_t at = text.find('\n'); at != std::string::npos; from = at + 1, at = text.find('\n', from)) {
    const std::string line = text.substr(from, at + 1 - from);
    ASSERT_EQ(::write(master, line.data(), line.size()), static_cast<ssize_t>(line.size()));
    if (++lines % 2 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the last epoch ends after 0.3 s of silence
  ::kill(d, SIGINT);
  ASSERT_EQ(waitExit(d, 30), 0) << suma::test::readWholeFile(work / "serial.log");
  ::close(master);
  ::close(slave);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::lock_guard<std::mutex> lock(bus.listener.mutex);
  // The log's 122 GGA + RMC epochs, all usable: DGPS (2), RTK float (5) and fixed (4). A pty, like a
  // serial port, drops what its reader does not take in time (4 KB): on a loaded machine a few.
  EXPECT_GE(bus.listener.fixes.size(), 110u) << suma::test::readWholeFile(work / "serial.log");
  EXPECT_LE(bus.listener.fixes.size(), 122u);
  std::size_t rtk = 0, with_altitude = 0;
  for (const auto& f : bus.listener.fixes) {
    EXPECT_NEAR(f.latitude_deg, 41.575, 0.01);
    EXPECT_NEAR(f.longitude_deg, -93.750, 0.01);
    with_altitude += std::isfinite(f.altitude_m) && std::isfinite(f.hdop);  // its GGA arrived
    rtk += f.fix_quality == suma::gnss_t::FIX_RTK_FIXED || f.fix_quality == suma::gnss_t::FIX_RTK_FLOAT;
  }
  EXPECT_GE(with_altitude, 105u);
  EXPECT_GE(rtk, 15u);
  EXPECT_TRUE(bus.listener.scans.empty());
  const std::string out = suma::test::readWholeFile(work / "serial.log");
  EXPECT_NE(out.find("nmea_gga "), std::string::npos) << out;
  std::cout << "serial: " << bus.listener.fixes.size() << " of 122 fixes, " << with_altitude << " with GGA\n";
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(LiveDriver, SimulatedVlp16DriveReplayedOverUdpThroughDriverAndOdometryFollowsTheGroundTruth) {
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the live driver test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_live_sim_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string pcap = (work / "drive.pcap").string();
  // 80 VLP-16 scans (8 s, 64 m of the block route at 8 m/s), the drive also as the sensor's packets;
  // each firing from the pose of its moment, as a real sensor measures (motion distortion).
  ASSERT_EQ(waitExit(spawn({SUMA_BIN, "sim", "--out", (work / "sim").string(), "--sensor", "vlp16", "--scans",
                            "80", "--motion-distortion", "--pcap", pcap},
                           work / "sim.log"),
                     120),
            0)
      << suma::test::readWholeFile(work / "sim.log");
  ASSERT_EQ(waitExit(spawn({SUMA_BIN, "run", (work / "sim/sequences/00").string(), "--out",
                            (work / "run").string(), "--sensor", "vlp16", "--no-loops", "--gnss-factors",
                            "auto", "--config", deskewOnOverlay(work)},
                           work / "run.log"),
                     300),
            0)
      << suma::test::readWholeFile(work / "run.log");
  // MRPT 2.5.8 decodes one of the two firing sequences of a block: 900 columns (the shipped config).
  const pid_t odometry =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "o").string(), "--config",
             std::string(SUMA_SOURCE_DIR) + "/docs/sensor-vlp16-mrpt.yaml", "--no-loops"},
            work / "odometry.log");
  const pid_t driver =
      spawn({SUMA_BIN, "driver", "--velodyne-udp", "2368", "--lcm", kUrl}, work / "driver.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // both started (MRPT bound, Vulkan up)
  const auto r = suma::test::replayPcap(pcap, 0.5);  // half the sensor pace (377 packets/s): see above
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.sent, 80u * 76u);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ::kill(driver, SIGINT);
  ASSERT_EQ(waitExit(driver, 30), 0) << suma::test::readWholeFile(work / "driver.log");
  ASSERT_EQ(waitExit(odometry, 120), 0) << suma::test::readWholeFile(work / "odometry.log");

  // Scan i of the drive is the one stamped 2020-01-01 00:00:00 UTC + 0.1 i s (the capture's clock).
  const auto est = suma::io::readTumTrajectory((work / "o" / "poses_tum.txt").string());
  const auto gt_all = suma::io::readKittiPoses((work / "run" / "ground_truth_kitti_poses.txt").string());
  ASSERT_EQ(gt_all.size(), 80u);
  for (const auto& p : est) {
    const double i = (p.timestamp_s - 1577836800.0) / 0.1;
    ASSERT_TRUE(i >= 0.0 && i < 80.0) << p.timestamp_s;
  }
  const suma::Trajectory gt = truthAtTimes(gt_all, 1577836800.0, est);  // associated by time
  // MRPT returns a rotation when the next begins: the last one stays; live, a scan the odometry
  // could not take in time is dropped (counted), and packets the driver missed merge rotations.
  EXPECT_GE(est.size(), 60u) << suma::test::readWholeFile(work / "odometry.log");
  EXPECT_LE(est.size(), 79u);
  const double ate = suma::eval::computeAte(est, gt).rmse_m;
  const double ate_run =
      suma::eval::computeAte(suma::io::readKittiPoses((work / "run" / "poses_kitti.txt").string()), gt_all)
          .rmse_m;
  std::cout << "simulated VLP-16 drive over UDP: " << est.size() << " poses, ATE " << ate
            << " m (suma run on the "
            << "simulated scans: " << ate_run << " m)\n";
  // Half the returns (MRPT decodes one firing sequence per block) and 2 mm ranges: still on the track.
  EXPECT_LT(ate, std::max(0.05, 2.0 * ate_run));

  // The same capture read by MRPT's pcap reader, lossless (the driver waits for the odometry's
  // acknowledgements): every rotation MRPT returns is processed, none dropped.
  const pid_t odo2 =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "o2").string(), "--config",
             std::string(SUMA_SOURCE_DIR) + "/docs/sensor-vlp16-mrpt.yaml", "--no-loops", "--lossless"},
            work / "odometry2.log");
  const pid_t drv2 =
      spawn({SUMA_BIN, "driver", "--velodyne-pcap", pcap, "--rate", "0", "--lossless", "--lcm", kUrl},
            work / "driver2.log");
  ASSERT_EQ(waitExit(drv2, 120), 0) << suma::test::readWholeFile(work / "driver2.log");
  ASSERT_EQ(waitExit(odo2, 60), 0) << suma::test::readWholeFile(work / "odometry2.log");
  EXPECT_NE(suma::test::readWholeFile(work / "driver2.log").find("79 scans published"), std::string::npos)
      << suma::test::readWholeFile(work / "driver2.log");
  const auto est2 = suma::io::readTumTrajectory((work / "o2" / "poses_tum.txt").string());
  ASSERT_EQ(est2.size(), 79u);
  const suma::Trajectory gt2 = truthAtTimes(gt_all, 1577836800.0, est2);
  const double ate2 = suma::eval::computeAte(est2, gt2).rmse_m;
  std::cout << "the capture through the pcap reader, lossless: " << est2.size() << " poses, ATE " << ate2
            << " m\n";
  EXPECT_LT(ate2, std::max(0.05, 2.0 * ate_run));
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

// The simulated HDL-64E (suma sim --pcap, decision 108) through MRPT's pcap reader as an HDL64 with
// the capture's db.xml, lossless into the odometry with docs/sensor-hdl64-mrpt.yaml: MRPT 2.5.8
// decodes 32 of the 64 lasers (every other beam of the simulated fan), and the odometry follows the
// ground truth on them. Over UDP an HDL-64E's ~3480 packets/s are beyond MRPT's loop (~1000/s):
// only the pcap reader here.
TEST(LiveDriver, SimulatedHdl64CaptureThroughMrptsPcapReaderAndOdometryFollowsTheGroundTruth) {
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the live driver test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_live_sim64_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string pcap = (work / "drive.pcap").string();
  constexpr int kScans = 40;  // 4 s, 32 m of the block route
  ASSERT_EQ(waitExit(spawn({SUMA_BIN, "sim", "--out", (work / "sim").string(), "--sensor", "kitti_hdl64",
                            "--scans", std::to_string(kScans), "--motion-distortion", "--pcap", pcap},
                           work / "sim.log"),
                     120),
            0)
      << suma::test::readWholeFile(work / "sim.log");
  ASSERT_EQ(waitExit(spawn({SUMA_BIN, "run", (work / "sim/sequences/00").string(), "--out",
                            (work / "run").string(), "--sensor", "kitti_hdl64", "--no-loops",
                            "--gnss-factors", "off", "--config", deskewOnOverlay(work)},
                           work / "run.log"),
                     300),
            0)
      << suma::test::readWholeFile(work / "run.log");
  const pid_t odometry =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "o").string(), "--config",
             std::string(SUMA_SOURCE_DIR) + "/docs/sensor-hdl64-mrpt.yaml", "--no-loops", "--lossless"},
            work / "odometry.log");
  const pid_t driver =
      spawn({SUMA_BIN, "driver", "--velodyne-pcap", pcap, "--velodyne-model", "HDL64",
             "--velodyne-calibration", pcap + ".db.xml", "--rate", "0", "--lossless", "--lcm", kUrl},
            work / "driver.log");
  ASSERT_EQ(waitExit(driver, 120), 0) << suma::test::readWholeFile(work / "driver.log");
  ASSERT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / "odometry.log");
  const std::string log = suma::test::readWholeFile(work / "driver.log");
  EXPECT_NE(log.find("39 scans published"), std::string::npos) << log;           // the last rotation stays
  EXPECT_NE(log.find("velodyne_data_packets 13572"), std::string::npos) << log;  // 39 x 348
  const auto est = suma::io::readKittiPoses((work / "o" / "poses_kitti.txt").string());
  const auto gt_all = suma::io::readKittiPoses((work / "run" / "ground_truth_kitti_poses.txt").string());
  ASSERT_EQ(est.size(), static_cast<std::size_t>(kScans - 1));
  ASSERT_EQ(gt_all.size(), static_cast<std::size_t>(kScans));
  const suma::Trajectory gt(gt_all.begin(), gt_all.begin() + kScans - 1);
  const double ate = suma::eval::computeAte(est, gt).rmse_m;
  const double ate_run =
      suma::eval::computeAte(suma::io::readKittiPoses((work / "run" / "poses_kitti.txt").string()), gt_all)
          .rmse_m;
  std::cout << "simulated HDL-64E capture through MRPT (32 of 64 lasers), lossless: " << est.size()
            << " poses, ATE " << ate << " m (suma run on the simulated 64-beam scans: " << ate_run << " m)\n";
  EXPECT_LT(ate, std::max(0.05, 2.0 * ate_run));
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

// Raw sweeps on the live path (decision 113): a VLP-16 drive simulated with motion distortion (each
// firing from the pose of its moment, as a real sensor measures), read by MRPT's pcap reader, whose
// per-point times reach the odometry over LCM: with odometry.deskew auto the odometry deskews by
// them and follows the ground truth more closely than with deskewing off.
TEST(LiveDriver, RawVlp16SweepsAreDeskewedByTheirPerPointTimes) {
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the live driver test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_live_raw_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string pcap = (work / "drive.pcap").string();
  constexpr int kScans = 60;  // 6 s, 48 m of the block route at 8 m/s, from its first corner on
  ASSERT_EQ(waitExit(spawn({SUMA_BIN, "sim", "--out", (work / "sim").string(), "--sensor", "vlp16", "--scans",
                            std::to_string(kScans), "--motion-distortion", "--pcap", pcap},
                           work / "sim.log"),
                     120),
            0)
      << suma::test::readWholeFile(work / "sim.log");
  // suma run on the drive's KITTI layout writes its ground truth in the velodyne frame.
  ASSERT_EQ(
      waitExit(spawn({SUMA_BIN, "run", (work / "sim/sequences/00").string(), "--out", (work / "run").string(),
                      "--sensor", "vlp16", "--no-loops", "--gnss-factors", "off"},
                     work / "run.log"),
               300),
      0)
      << suma::test::readWholeFile(work / "run.log");
  const auto gt_all = suma::io::readKittiPoses((work / "run" / "ground_truth_kitti_poses.txt").string());
  ASSERT_EQ(gt_all.size(), static_cast<std::size_t>(kScans));
  const std::string sensor =
      suma::test::readWholeFile(fs::path(SUMA_SOURCE_DIR) / "docs/sensor-vlp16-mrpt.yaml");
  auto odometryAte = [&](const std::string& deskew) {
    const fs::path config = work / ("deskew_" + deskew + ".yaml");
    std::ofstream(config) << sensor << "odometry:\n  deskew: " << deskew << "\n";
    const fs::path out = work / ("o_" + deskew);
    const pid_t odometry = spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", out.string(), "--config",
                                  config.string(), "--no-loops", "--lossless"},
                                 work / ("odometry_" + deskew + ".log"));
    const pid_t driver =
        spawn({SUMA_BIN, "driver", "--velodyne-pcap", pcap, "--rate", "0", "--lossless", "--lcm", kUrl},
              work / ("driver_" + deskew + ".log"));
    EXPECT_EQ(waitExit(driver, 120), 0) << suma::test::readWholeFile(work / ("driver_" + deskew + ".log"));
    EXPECT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / ("odometry_" + deskew + ".log"));
    // poses_kitti.txt: one pose per scan at the scan's time (a deskewed pose is at its sweep's middle).
    const auto est = suma::io::readKittiPoses((out / "poses_kitti.txt").string());
    EXPECT_EQ(est.size(), static_cast<std::size_t>(kScans - 1));  // the last rotation stays in MRPT
    const suma::Trajectory gt(gt_all.begin(), gt_all.begin() + static_cast<std::ptrdiff_t>(est.size()));
    return suma::eval::computeAte(est, gt).rmse_m;
  };
  const double ate_off = odometryAte("off"), ate_auto = odometryAte("auto");
  std::cout << "raw VLP-16 sweeps through MRPT: ATE deskew off " << ate_off << " m, auto " << ate_auto
            << " m\n";
  EXPECT_LT(ate_auto, 0.25 * ate_off);  // measured: off 0.234 m, auto 0.013 m
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
