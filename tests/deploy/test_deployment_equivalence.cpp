// The deployment against `suma run` (issue 15's equivalence; both with --gnss-factors auto, the
// post-run GNSS factors: the online ones across the deployment are test_gnss_deployment's, decision
// 104; with loops on the odometry would otherwise default to online): `suma driver
// --lossless` and `suma odometry --lossless` as real processes over udpm inside a private network namespace,
// loops off, on KITTI raw drives 0048 and 0052: the poses file and the map are byte-identical to `suma run`'s
// on the same drive; the TUM poses differ only in timestamps below a microsecond (scan_t.utime is
// microseconds). And a running `suma odometry` that receives malformed, truncated and wrong-type messages
// counts them, logs each kind once, and goes on. Under 5 % packet loss (nftables on the namespace's input
// hook): lossless still gives byte-identical poses (resends); live, the lost scans are counted and no
// pose-graph edge is lost. A deployment recorded with lcm-logger replays to the same poses, through `suma
// driver LOG --lossless` and through lcm-logplayer into a live odometry. Three network namespaces joined by
// veth pairs and a bridge stand for three computers (driver, odometry, graph; ttl=1): the same poses as suma
// run. The GNSS fixes cross as gnss_t: the deployment's georeferenced outputs are suma run's (0048 has OXTS
// fixes, 0052 none).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <sched.h>
#include <signal.h>

#include "netns.hpp"
#include "suma/deploy/lcm_log_source.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

using suma::test::spawn;
using suma::test::waitExit;

struct Tum {
  std::vector<double> t;
  std::vector<std::string> pose;  // the columns after the timestamp, as written
};

Tum readTum(const fs::path& p) {
  Tum out;
  std::istringstream in(suma::test::readWholeFile(p));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto sp = line.find(' ');
    out.t.push_back(std::stod(line.substr(0, sp)));
    out.pose.push_back(line.substr(sp + 1));
  }
  return out;
}

/// The numbers of a text in order, and the text with each number replaced by '#'.
std::pair<std::vector<double>, std::string> numbersOf(const std::string& text) {
  static const std::regex number(R"([-+]?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?)");
  std::vector<double> values;
  std::string rest;
  std::size_t at = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it) {
    values.push_back(std::stod(it->str()));
    rest += text.substr(at, static_cast<std::size_t>(it->position()) - at) + "#";
    at = static_cast<std::size_t>(it->position() + it->length());
  }
  return {values, rest + text.substr(at)};
}

/// The georeferenced outputs of the deployment (from the gnss_t the driver published) against suma
/// run's (from the input's fixes): both or neither, the same words, numbers within 0.1 mm (fix and
/// scan times cross LCM in microseconds).
void expectSameGeoreference(const std::string& name, const fs::path& ref, const fs::path& odo) {
  for (const char* f : {"georef.json", "trajectory.geojson", "poses_utm_tum.txt", "gnss_residuals.csv"}) {
    ASSERT_EQ(fs::exists(ref / f), fs::exists(odo / f)) << name << ": " << f;
    if (!fs::exists(ref / f)) continue;
    const auto a = numbersOf(suma::test::readWholeFile(ref / f)),
               b = numbersOf(suma::test::readWholeFile(odo / f));
    EXPECT_EQ(a.second, b.second) << name << ": " << f << " differs in more than its numbers";
    ASSERT_EQ(a.first.size(), b.first.size()) << name << ": " << f;
    std::size_t off = 0;
    for (std::size_t k = 0; k < a.first.size(); ++k)
      if (std::abs(a.first[k] - b.first[k]) > 1e-4 + 1e-9 * std::abs(a.first[k])) ++off;
    EXPECT_EQ(off, 0u) << name << ": " << off << " numbers of " << f << " differ by more than 0.1 mm";
  }
  ASSERT_EQ(fs::exists(ref / "map.las"), fs::exists(odo / "map.las")) << name;
  if (fs::exists(ref / "map.las")) {
    EXPECT_EQ(fs::file_size(ref / "map.las"), fs::file_size(odo / "map.las")) << name << ": map.las";
  }
}

/// Enters a private network namespace with loopback multicast; skips (locally) or fails (CI).
void checkDrive(const std::string& name, const std::string& drive) {
  const fs::path work =
      fs::temp_directory_path() / ("suma_equivalence_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path ref = work / "run", odo = work / "odometry";

  const pid_t run =
      spawn({SUMA_BIN, "run", drive, "--out", ref.string(), "--no-loops", "--gnss-factors", "auto"},
            work / "run.log");
  ASSERT_EQ(waitExit(run, 600), 0) << suma::test::readWholeFile(work / "run.log");

  const pid_t odometry =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", odo.string(), "--no-loops", "--lossless"},
            work / "odometry.log");
  // The driver may start first: in lossless mode it resends what nobody acknowledged.
  const pid_t driver = spawn(
      {SUMA_BIN, "driver", drive, "--lcm", kUrl, "--lossless", "--window", "4", "--resend-timeout", "1"},
      work / "driver.log");
  const int driver_exit = waitExit(driver, 600);
  const int odometry_exit = waitExit(odometry, 60);
  ASSERT_EQ(driver_exit, 0) << suma::test::readWholeFile(work / "driver.log");
  ASSERT_EQ(odometry_exit, 0) << suma::test::readWholeFile(work / "odometry.log");
  const std::string driver_log = suma::test::readWholeFile(work / "driver.log");
  EXPECT_NE(driver_log.find("end acknowledged"), std::string::npos) << driver_log;

  const std::string a = suma::test::readWholeFile(ref / "poses_kitti.txt"),
                    b = suma::test::readWholeFile(odo / "poses_kitti.txt");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), std::count(b.begin(), b.end(), '\n'));
  EXPECT_TRUE(a == b) << name << ": poses_kitti.txt differs between suma run and the deployment";
  EXPECT_TRUE(suma::test::readWholeFile(ref / "map.ply") == suma::test::readWholeFile(odo / "map.ply"))
      << name << ": map.ply differs";
  const Tum ta = readTum(ref / "poses_tum.txt"), tb = readTum(odo / "poses_tum.txt");
  ASSERT_EQ(ta.t.size(), tb.t.size());
  for (std::size_t i = 0; i < ta.t.size(); ++i) {
    EXPECT_EQ(ta.pose[i], tb.pose[i]) << "scan " << i;
    EXPECT_LE(std::abs(ta.t[i] - tb.t[i]), 1e-6) << "scan " << i;
  }
  expectSameGeoreference(name, ref, odo);
  const std::string report = suma::test::readWholeFile(odo / "report.json");
  EXPECT_NE(report.find("\"scans_dropped\": 0"), std::string::npos) << report;
  EXPECT_NE(report.find("\"gnss_invalid\": 0"), std::string::npos) << report;
  EXPECT_NE(report.find("\"decode_errors\": 0"), std::string::npos) << report;
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

}  // namespace

TEST(DeploymentEquivalence, LosslessDriverAndOdometryOverUdpmMatchSumaRunBitForBit) {
  SUMA_REQUIRE_KITTI_DRIVE(d48, "2011_09_26_drive_0048_sync");
  SUMA_REQUIRE_KITTI_DRIVE(d52, "2011_09_26_drive_0052_sync");
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the udpm deployment test runs only where it is";
  }
  checkDrive("0048", d48);
  checkDrive("0052", d52);
}

namespace {

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

struct StatusWatch {
  std::atomic<bool> odometry{false};
  void on(const lcm::ReceiveBuffer*, const std::string&, const suma::status_t* m) {
    if (m->process == "odometry") odometry = true;
  }
};

}  // namespace

TEST(DeploymentEquivalence, OdometryProcessCountsBadMessagesLogsEachKindOnceAndGoesOn) {
  SUMA_REQUIRE_KITTI_DRIVE(d48, "2011_09_26_drive_0048_sync");
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the udpm deployment test runs only where it is";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_bad_messages_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const pid_t odometry =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "o").string(), "--no-loops", "--lossless"},
            work / "odometry.log");
  lcm::LCM bus(kUrl);
  ASSERT_TRUE(bus.good());
  StatusWatch watch;
  bus.subscribe(suma::ipc::kStatusChannel, &StatusWatch::on, &watch);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!watch.odometry && std::chrono::steady_clock::now() < until) bus.handleTimeout(100);
  ASSERT_TRUE(watch.odometry) << "the odometry never published a status: "
                              << suma::test::readWholeFile(work / "odometry.log");

  suma::Scan scan;
  scan.points = {{1, 2, 3, 4}, {5, 6, 7, 8}};
  const suma::scan_t good = suma::ipc::toMessage(scan, 0, "velodyne");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(good.getEncodedSize()));
  good.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::uint8_t garbage[] = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3, 4, 5};
  for (int k = 0; k < 3; ++k) {
    bus.publish(suma::ipc::kScanChannel, garbage, sizeof(garbage));
    bus.publish(suma::ipc::kScanChannel, bytes.data(), static_cast<unsigned>(bytes.size() - 5));  // truncated
    suma::pose_t wrong{};
    bus.publish(suma::ipc::kScanChannel, &wrong);  // another type on the channel
    suma::scan_t bad = good;
    bad.num_coords = 3;
    bus.publish(suma::ipc::kScanChannel, &bad);  // sizes disagree
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t driver =
      spawn({SUMA_BIN, "driver", d48, "--lcm", kUrl, "--lossless", "--max-scans", "5"}, work / "driver.log");
  ASSERT_EQ(waitExit(driver, 120), 0) << suma::test::readWholeFile(work / "driver.log");
  ASSERT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / "odometry.log");
  const std::string log = suma::test::readWholeFile(work / "odometry.log");
  EXPECT_EQ(occurrences(log, "is no scan_t"), 1u) << log;
  EXPECT_EQ(occurrences(log, "array sizes disagree"), 1u) << log;
  const std::string report = suma::test::readWholeFile(work / "o" / "report.json");
  EXPECT_NE(report.find("\"decode_errors\": 9"), std::string::npos) << report;
  EXPECT_NE(report.find("\"invalid_messages\": 3"), std::string::npos) << report;
  EXPECT_NE(report.find("\"scans_processed\": 5"), std::string::npos) << report;
  const std::string poses = suma::test::readWholeFile(work / "o" / "poses_kitti.txt");
  EXPECT_EQ(std::count(poses.begin(), poses.end(), '\n'), 5);
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

namespace {

/// 5 % of every packet the namespace receives dropped (this kernel has no netem).
bool dropFivePercent(std::string& why) {
  if (std::system("command -v nft >/dev/null") != 0) {
    why = "nft (package nftables) is not installed";
    return false;
  }
  if (std::system("nft add table inet suma_loss && nft add chain inet suma_loss in "
                  "'{ type filter hook input priority 0; }' && "
                  "nft add rule inet suma_loss in numgen random mod 100 lt 5 drop") != 0) {
    why = "cannot add the nftables drop rule";
    return false;
  }
  return true;
}

std::string counter(const std::string& report, const std::string& name) {
  const std::string key = "\"" + name + "\": ";
  const auto at = report.find(key);
  if (at == std::string::npos) return "";
  return report.substr(at + key.size(), report.find_first_of(",}", at) - at - key.size());
}

}  // namespace

TEST(DeploymentEquivalence, FivePercentPacketLoss) {
  SUMA_REQUIRE_KITTI_DRIVE(d48, "2011_09_26_drive_0048_sync");
  SUMA_REQUIRE_KITTI_DRIVE(d52, "2011_09_26_drive_0052_sync");
  std::string why;
  if (!suma::test::enterLoopbackNamespace(why) || !dropFivePercent(why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the packet-loss test runs only where it can";
  }
  const fs::path work = fs::temp_directory_path() / ("suma_loss_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);

  // Lossless: every scan arrives in the end (resent), the poses are suma run's.
  const pid_t run =
      spawn({SUMA_BIN, "run", d48, "--out", (work / "run").string(), "--no-loops", "--gnss-factors", "auto"},
            work / "run.log");
  ASSERT_EQ(waitExit(run, 600), 0) << suma::test::readWholeFile(work / "run.log");
  pid_t odometry = spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "lossless").string(),
                          "--no-loops", "--lossless"},
                         work / "lossless.log");
  pid_t driver = spawn({SUMA_BIN, "driver", d48, "--lcm", kUrl, "--lossless", "--resend-timeout", "0.3"},
                       work / "driver_lossless.log");
  ASSERT_EQ(waitExit(driver, 600), 0) << suma::test::readWholeFile(work / "driver_lossless.log");
  ASSERT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / "lossless.log");
  EXPECT_TRUE(suma::test::readWholeFile(work / "run" / "poses_kitti.txt") ==
              suma::test::readWholeFile(work / "lossless" / "poses_kitti.txt"))
      << "lossless under 5 % loss: poses differ from suma run";
  EXPECT_EQ(suma::test::readWholeFile(work / "driver_lossless.log").find(" (0 resent"), std::string::npos)
      << "5 % loss of ~30 fragments per scan must have cost resends: "
      << suma::test::readWholeFile(work / "driver_lossless.log");

  // Live, loops on, the graph as a process: scans lost are counted, every edge reaches the graph.
  const pid_t graph =
      spawn({SUMA_BIN, "graph", "--lcm", kUrl, "--journal", (work / "g.jnl").string()}, work / "graph.log");
  odometry = spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "live").string(), "--graph-timeout",
                    "60", "--gnss-factors", "auto"},
                   work / "live.log");
  std::this_thread::sleep_for(std::chrono::seconds(2));  // live: scans before it listens are lost
  driver = spawn({SUMA_BIN, "driver", d52, "--lcm", kUrl, "--rate", "1"}, work / "driver_live.log");
  ASSERT_EQ(waitExit(driver, 600), 0) << suma::test::readWholeFile(work / "driver_live.log");
  ASSERT_EQ(waitExit(odometry, 120), 0) << suma::test::readWholeFile(work / "live.log");
  ::kill(graph, SIGTERM);
  EXPECT_EQ(waitExit(graph, 60), 0) << suma::test::readWholeFile(work / "graph.log");
  const std::string report = suma::test::readWholeFile(work / "live" / "report.json");
  const long processed = std::stol(counter(report, "scans_processed"));
  const long lost = std::stol(counter(report, "scans_lost"));
  const long dropped = std::stol(counter(report, "scans_dropped"));
  EXPECT_GT(lost, 0) << report;
  EXPECT_GT(processed, 0) << report;
  EXPECT_EQ(processed + lost + dropped, 78) << "every scan accounted for: " << report;
  EXPECT_EQ(counter(report, "end_of_stream"), "1") << report;
  EXPECT_EQ(counter(report, "edges_unacknowledged"), "0") << "an edge was lost: " << report;
  const std::string sent = counter(report, "edges_sent");
  EXPECT_EQ(std::stol(counter(report, "edges_acked_seq")) + 1, std::stol(sent)) << report;
  EXPECT_NE(suma::test::readWholeFile(work / "graph.log").find(sent + " edges held"), std::string::npos)
      << "the graph holds every edge: " << suma::test::readWholeFile(work / "graph.log") << " sent " << sent;
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(DeploymentEquivalence, RecordedWithLcmLoggerReplaysToTheSamePoses) {
  SUMA_REQUIRE_KITTI_DRIVE(d48, "2011_09_26_drive_0048_sync");
  std::string why;
  if (std::system("command -v lcm-logger >/dev/null && command -v lcm-logplayer >/dev/null") != 0) {
    why = "lcm-logger / lcm-logplayer (package liblcm-bin) are not installed";
  } else {
    suma::test::enterLoopbackNamespace(why);
  }
  if (!why.empty()) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  const fs::path work = fs::temp_directory_path() / ("suma_replay_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const pid_t run =
      spawn({SUMA_BIN, "run", d48, "--out", (work / "run").string(), "--no-loops", "--gnss-factors", "auto"},
            work / "run.log");
  ASSERT_EQ(waitExit(run, 600), 0) << suma::test::readWholeFile(work / "run.log");

  // Record a 10 Hz drive (the driver alone: a live sensor does not wait for anyone).
  const std::string log = (work / "drive.lcm").string();
  const pid_t logger = ::fork();
  if (logger == 0) {
    ::execlp("lcm-logger", "lcm-logger", "-q", "-f", (std::string("--lcm-url=") + kUrl).c_str(), log.c_str(),
             static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The logger creates its file once it listens.
  for (int k = 0; k < 200 && !fs::exists(log); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t driver = spawn({SUMA_BIN, "driver", d48, "--lcm", kUrl, "--rate", "1", "--end-timeout", "0.5"},
                             work / "driver.log");
  ASSERT_EQ(waitExit(driver, 120), 0) << suma::test::readWholeFile(work / "driver.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(logger, SIGINT);
  waitExit(logger, 10);
  const suma::deploy::LcmLogSource recorded(log);
  ASSERT_EQ(recorded.size(), 22u) << "lcm-logger missed scans";
  EXPECT_EQ(recorded.gnss().size(), 22u);

  // 1. suma driver replays the log (lossless).
  pid_t odometry =
      spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "a").string(), "--no-loops", "--lossless"},
            work / "a.log");
  const pid_t replay = spawn({SUMA_BIN, "driver", log, "--lcm", kUrl, "--lossless"}, work / "replay.log");
  ASSERT_EQ(waitExit(replay, 300), 0) << suma::test::readWholeFile(work / "replay.log");
  ASSERT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / "a.log");
  EXPECT_TRUE(suma::test::readWholeFile(work / "run" / "poses_kitti.txt") ==
              suma::test::readWholeFile(work / "a" / "poses_kitti.txt"))
      << "suma driver LOG --lossless: poses differ from suma run";

  // 2. lcm-logplayer at a quarter of the speed into a live odometry (time for every scan).
  odometry = spawn({SUMA_BIN, "odometry", "--lcm", kUrl, "--out", (work / "b").string(), "--no-loops"},
                   work / "b.log");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < until &&
         suma::test::readWholeFile(work / "b.log").find("waiting for scans") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t player = ::fork();
  if (player == 0) {
    ::execlp("lcm-logplayer", "lcm-logplayer", "-s", "0.25", (std::string("--lcm-url=") + kUrl).c_str(),
             log.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  EXPECT_EQ(waitExit(player, 120), 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ::kill(odometry, SIGINT);  // it may have ended already on the recorded scan_end_t
  ASSERT_EQ(waitExit(odometry, 60), 0) << suma::test::readWholeFile(work / "b.log");
  const std::string report = suma::test::readWholeFile(work / "b" / "report.json");
  EXPECT_NE(report.find("\"scans_processed\": 22"), std::string::npos) << report;
  EXPECT_TRUE(suma::test::readWholeFile(work / "run" / "poses_kitti.txt") ==
              suma::test::readWholeFile(work / "b" / "poses_kitti.txt"))
      << "lcm-logplayer -> suma odometry: poses differ from suma run";
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

namespace {

/// Three "computers" (named network namespaces) on one bridge; removed again on destruction.
struct ThreeHosts {
  std::string suffix = std::to_string(::getpid());
  std::vector<std::string> names;
  bool ok = false;
  std::string ns(const std::string& host) const { return "suma_" + host + "_" + suffix; }
  ThreeHosts() {
    std::string cmd =
        "ip link set lo up && ip link add br0 type bridge && "
        "ip link set br0 type bridge mcast_snooping 0 && ip link set br0 up";
    int i = 1;
    for (const char* h : {"drv", "odo", "gph"}) {
      const std::string n = ns(h);
      names.push_back(n);
      cmd += " && ip netns add " + n + " && ip link add v_" + h + " type veth peer name eth0 netns " + n +
             " && ip link set v_" + h + " master br0 up && ip -n " + n + " link set lo up && ip -n " + n +
             " addr add 10.77.0." + std::to_string(i++) + "/24 dev eth0 && ip -n " + n +
             " link set eth0 up multicast on && ip -n " + n + " route add 224.0.0.0/4 dev eth0";
    }
    ok = std::system(cmd.c_str()) == 0;
  }
  ~ThreeHosts() {
    for (const auto& n : names) std::system(("ip netns del " + n + " 2>/dev/null").c_str());
  }
};

}  // namespace

TEST(DeploymentEquivalence, ThreeHostsOnABridgeWithTtl1GiveSumaRunsPoses) {
  SUMA_REQUIRE_KITTI_DRIVE(d48, "2011_09_26_drive_0048_sync");
  std::string why;
  if (::unshare(CLONE_NEWNET) != 0) why = "a private network namespace is not permitted here";
  std::unique_ptr<ThreeHosts> hosts;
  if (why.empty()) {
    hosts = std::make_unique<ThreeHosts>();
    if (!hosts->ok) why = "cannot build three namespaces with veth pairs and a bridge (iproute2?)";
  }
  if (!why.empty()) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  const char* url = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304";
  const fs::path work = fs::temp_directory_path() / ("suma_hosts_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  // Loops on (0048 has no loop closure, so the graph process changes no pose: suma run's poses).
  const pid_t run = spawn({SUMA_BIN, "run", d48, "--out", (work / "run").string(), "--gnss-factors", "auto"},
                          work / "run.log");
  ASSERT_EQ(waitExit(run, 600), 0) << suma::test::readWholeFile(work / "run.log");
  const auto on = [&](const std::string& host, std::vector<std::string> args) {
    std::vector<std::string> full{"/usr/bin/env", "ip", "netns", "exec", hosts->ns(host), SUMA_BIN};
    full.insert(full.end(), args.begin(), args.end());
    return full;
  };
  const auto spawnOn = [&](const std::string& host, const std::vector<std::string>& args,
                           const fs::path& log) {
    const std::vector<std::string> full = on(host, args);
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string l = log.string();
      if (std::freopen(l.c_str(), "w", stderr) == nullptr ||
          std::freopen(l.c_str(), "a", stdout) == nullptr) {
        ::_exit(126);
      }
      std::vector<char*> argv;
      for (const auto& a : full) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  };
  const pid_t graph =
      spawnOn("gph", {"graph", "--lcm", url, "--journal", (work / "g.jnl").string()}, work / "graph.log");
  const pid_t odometry = spawnOn(
      "odo",
      {"odometry", "--lcm", url, "--out", (work / "o").string(), "--lossless", "--gnss-factors", "auto"},
      work / "odometry.log");
  const pid_t driver = spawnOn("drv", {"driver", d48, "--lcm", url, "--lossless"}, work / "driver.log");
  ASSERT_EQ(waitExit(driver, 600), 0) << suma::test::readWholeFile(work / "driver.log");
  ASSERT_EQ(waitExit(odometry, 120), 0) << suma::test::readWholeFile(work / "odometry.log");
  ::kill(graph, SIGTERM);
  EXPECT_EQ(waitExit(graph, 60), 0) << suma::test::readWholeFile(work / "graph.log");
  EXPECT_TRUE(suma::test::readWholeFile(work / "run" / "poses_kitti.txt") ==
              suma::test::readWholeFile(work / "o" / "poses_kitti.txt"))
      << "three hosts: poses differ from suma run";
  const std::string report = suma::test::readWholeFile(work / "o" / "report.json");
  EXPECT_NE(report.find("\"edges_sent\": 21"), std::string::npos) << report;
  EXPECT_NE(report.find("\"edges_unacknowledged\": 0"), std::string::npos) << report;
  EXPECT_NE(suma::test::readWholeFile(work / "graph.log").find("21 edges held"), std::string::npos)
      << suma::test::readWholeFile(work / "graph.log");
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
