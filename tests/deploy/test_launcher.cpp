// `suma up` as a user runs it, inside a private network namespace with udpm: the whole deployment
// (graph, odometry, driver) on KITTI raw 0052; the graph process killed with SIGKILL mid-drive is
// restarted after its back-off and the deployment ends cleanly; SIGINT stops the processes in
// reverse order with the odometry's outputs flushed.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>

#include "netns.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/lcm_preflight.hpp"
#include "suma/deploy/supervisor.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

#define SUMA_REQUIRE_NAMESPACE()                                                   \
  do {                                                                             \
    std::string why_;                                                              \
    if (!suma::test::enterLoopbackNamespace(why_)) {                               \
      if (suma::test::inCi()) FAIL() << why_ << "; CI=true, so this is a failure"; \
      GTEST_SKIP() << why_ << ": the launcher test runs only where it is";         \
    }                                                                              \
  } while (0)

/// `suma up FILE` with its stdout read line by line; on_line sees each as it comes.
struct Up {
  pid_t pid = -1;
  int fd = -1;
  std::vector<std::string> lines;
  int rc = -1;

  void start(const fs::path& yaml) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid = ::fork();
    if (pid == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(fds[1], STDERR_FILENO);
      ::close(fds[0]);
      ::execl(SUMA_BIN, SUMA_BIN, "up", yaml.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    fd = fds[0];
  }
  /// Reads until EOF, calling on_line per line; then waits for the exit status.
  template <class F>
  void read(F on_line) {
    std::string partial;
    char buf[4096];
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof(buf))) > 0) {
      partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = partial.find('\n')) != std::string::npos) {
        lines.push_back(partial.substr(0, nl));
        on_line(lines.back());
        partial.erase(0, nl + 1);
      }
    }
    ::close(fd);
    int status = 0;
    ::waitpid(pid, &status, 0);
    rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::size_t find(const std::string& text) const {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].find(text) != std::string::npos) return i;
    }
    return std::string::npos;
  }
  std::string all() const {
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    return s;
  }
};

fs::path writeYaml(const fs::path& dir, const std::string& drive, const std::string& driver_mode) {
  fs::create_directories(dir);
  const fs::path yaml = dir / "deploy.yaml";
  std::ofstream f(yaml);
  f << "lcm: \"udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304\"\n"
    << "restart: {max_restarts: 3, backoff_initial_s: 0.3, backoff_max_s: 2}\n"
    << "stop_timeout_s: 60\n"
    << "processes:\n"
    << "  - name: graph\n    args: [graph, --journal, " << (dir / "graph.jnl").string()
    << "]\n    daemon: true\n"
    << "  - name: odometry\n    args: [odometry, --out, " << (dir / "odometry").string()
    << ", --graph-timeout, 20]\n    restart: false\n"
    << "  - name: driver\n    args: [driver, " << drive << ", " << driver_mode << "]\n    restart: false\n";
  return yaml;
}

}  // namespace

TEST(Launcher, DeploymentFileIsValidated) {
  const fs::path dir = fs::temp_directory_path() / ("suma_up_yaml_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "bad.yaml")
      << "processes:\n  - name: a\n    args: [graph]\n  - name: a\n    args: [graph]\n";
  EXPECT_THROW(suma::deploy::loadDeployment((dir / "bad.yaml").string()), suma::ConfigError);
  std::ofstream(dir / "none.yaml") << "lcm: memq://\n";
  EXPECT_THROW(suma::deploy::loadDeployment((dir / "none.yaml").string()), suma::ConfigError);
  EXPECT_THROW(suma::deploy::loadDeployment((dir / "missing.yaml").string()), suma::ConfigError);
  std::ofstream(dir / "ok.yaml")
      << "lcm: memq://\nprocesses:\n  - {name: g, args: [graph, --journal, x], daemon: true}\n";
  const auto spec = suma::deploy::loadDeployment((dir / "ok.yaml").string());
  ASSERT_EQ(spec.processes.size(), 1u);
  EXPECT_TRUE(spec.processes[0].daemon);
  EXPECT_TRUE(spec.processes[0].restart);
  fs::remove_all(dir);
}

TEST(Launcher, GraphKilledWithSigkillIsRestartedAndTheDeploymentEnds) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0052_sync");
  SUMA_REQUIRE_NAMESPACE();
  const fs::path dir = fs::temp_directory_path() / ("suma_up_kill_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path yaml = writeYaml(dir, drive, "--rate, 1");  // 78 scans at 10 Hz: 7.8 s
  Up up;
  up.start(yaml);
  std::thread killer;
  bool killed = false;
  const std::regex started(R"(\[up\] started graph \(pid ([0-9]+)\))");
  up.read([&](const std::string& line) {
    std::smatch m;
    if (!killed && std::regex_search(line, m, started)) {
      killed = true;
      const pid_t graph = static_cast<pid_t>(std::stol(m[1]));
      killer = std::thread([graph] {
        std::this_thread::sleep_for(std::chrono::seconds(3));
        ::kill(graph, SIGKILL);
      });
    }
  });
  if (killer.joinable()) killer.join();
  const std::string out = up.all();
  EXPECT_EQ(up.rc, 0) << out;
  EXPECT_NE(up.find("[up] graph was killed by signal 9; restart 1"), std::string::npos) << out;
  EXPECT_NE(up.find("[up] graph: 2 starts, 1 restarts"), std::string::npos) << out;
  EXPECT_NE(up.find("[driver] suma driver: 78 scans published"), std::string::npos) << out;
  EXPECT_NE(up.find("[odometry] suma odometry: "), std::string::npos) << out;
  EXPECT_EQ(up.find("edges unacknowledged"), std::string::npos) << "every edge reached the journal: " << out;
  const std::string report = suma::test::readWholeFile(dir / "odometry" / "report.json");
  EXPECT_NE(report.find("\"end_of_stream\": 1"), std::string::npos) << report;
  EXPECT_NE(report.find("\"edges_unacknowledged\": 0"), std::string::npos) << report;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

TEST(Launcher, SigintStopsInReverseOrderWithOutputsFlushed) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0052_sync");
  SUMA_REQUIRE_NAMESPACE();
  const fs::path dir = fs::temp_directory_path() / ("suma_up_int_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path yaml = writeYaml(dir, drive, "--rate, 1");
  Up up;
  up.start(yaml);
  std::thread interrupter;
  up.read([&](const std::string& line) {
    if (!interrupter.joinable() && line.find("[up] started driver") != std::string::npos) {
      const pid_t pid = up.pid;
      interrupter = std::thread([pid] {
        std::this_thread::sleep_for(std::chrono::seconds(4));
        ::kill(pid, SIGINT);
      });
    }
  });
  interrupter.join();
  const std::string out = up.all();
  EXPECT_EQ(up.rc, 0) << out;
  const std::size_t d = up.find("[up] stopping driver"), o = up.find("[up] stopping odometry"),
                    g = up.find("[up] stopping graph");
  ASSERT_NE(d, std::string::npos) << out;
  // The odometry may end by itself once the driver announced the end; the graph is stopped last.
  ASSERT_NE(g, std::string::npos) << out;
  EXPECT_LT(d, g);
  if (o != std::string::npos) {
    EXPECT_LT(d, o);
    EXPECT_LT(o, g);
  }
  const std::string poses = suma::test::readWholeFile(dir / "odometry" / "poses_kitti.txt");
  const auto n = std::count(poses.begin(), poses.end(), '\n');
  EXPECT_GT(n, 5) << "the odometry wrote what it had";
  EXPECT_LT(n, 78) << "stopped before the end of the drive";
  const std::string report = suma::test::readWholeFile(dir / "odometry" / "report.json");
  // The driver, stopped first, announces the end: the odometry ends by the stream, not the signal.
  EXPECT_NE(report.find("\"status\": \"complete\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"scans_processed\": " + std::to_string(n) + ","), std::string::npos)
      << "every processed scan has its pose: " << report;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

TEST(Launcher, PreflightSaysWhatLcmNeedsAndHowToFixIt) {
  using L = suma::deploy::LcmFinding::Level;
  const auto has = [](const std::vector<suma::deploy::LcmFinding>& fs, L level, const std::string& text) {
    for (const auto& f : fs) {
      if (f.level == level && f.message.find(text) != std::string::npos) return true;
    }
    return false;
  };
  const auto memq = suma::deploy::checkLcmUrl("memq://");
  EXPECT_FALSE(has(memq, L::Error, "") || has(memq, L::Warning, ""));
  EXPECT_TRUE(has(suma::deploy::checkLcmUrl("carrier-pigeon://x"), L::Error, "not an LCM URL"));
  if (::unshare(CLONE_NEWNET) != 0) {
    if (suma::test::inCi()) FAIL() << "unshare -n refused; CI=true, so this is a failure";
    GTEST_SKIP() << "a private network namespace is not permitted here";
  }
  const std::string url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  // A fresh namespace: loopback down, no multicast route.
  EXPECT_TRUE(has(suma::deploy::checkLcmUrl(url), L::Error, "ip route add 224.0.0.0/4 dev lo"));
  ASSERT_EQ(
      std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo"), 0);
  const auto ok = suma::deploy::checkLcmUrl(url);
  EXPECT_FALSE(has(ok, L::Error, "")) << (ok.empty() ? "" : ok[0].message);
  EXPECT_TRUE(has(ok, L::Info, "ttl=0"));
  EXPECT_TRUE(
      has(suma::deploy::checkLcmUrl("udpm://239.255.76.67:7667?ttl=1"), L::Warning, "recv_buf_size=4194304"));
  EXPECT_TRUE(has(suma::deploy::checkLcmUrl("udpm://239.255.76.67:7667?ttl=1"), L::Info, "leaves this host"));
  EXPECT_TRUE(has(suma::deploy::checkLcmUrl("udpm://239.255.76.67:7667?recv_buf_size=999999999999"),
                  L::Warning, "sysctl -w net.core.rmem_max=999999999999"));
}
