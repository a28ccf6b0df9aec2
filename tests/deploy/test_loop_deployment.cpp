// The deployment on a simulated drive with loops (issue 15): `suma up` runs graph, odometry and a
// lossless driver over udpm in a private network namespace on the simulator's block drive (330
// scans at 12 m/s: one lap and 100 scans of it again). The graph process is killed with SIGKILL in
// the middle of the loop closures (once it holds 260 edges: the revisit starts at ~230) and the
// supervisor restarts it. The deployment closes the same loops as `suma run`, its ATE is within 10 %
// of `suma run`'s, and no edge is lost (the graph holds every edge the odometry sent). Both with
// --gnss-factors auto (the post-run GNSS factors; online across the deployment: test_gnss_deployment).
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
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
#include "suma/eval/ate.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

int runQuiet(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

std::string counter(const std::string& report, const std::string& name) {
  const std::string key = "\"" + name + "\": ";
  const auto at = report.find(key);
  if (at == std::string::npos) return "";
  return report.substr(at + key.size(), report.find_first_of(",}", at) - at - key.size());
}

struct GraphWatch {
  std::atomic<std::int64_t> edges_held{-1};
  void on(const lcm::ReceiveBuffer*, const std::string&, const suma::status_t* m) {
    if (m->process != "graph") return;
    for (int i = 0; i < m->num_counters; ++i) {
      if (m->counter_names[i] == "edges_held") edges_held = m->counter_values[i];
    }
  }
};

}  // namespace

TEST(LoopDeployment, GraphKilledDuringTheLoopsIsRestartedAndNothingIsLost) {
  if (::unshare(CLONE_NEWNET) != 0 ||
      std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") !=
          0) {
    const char* why = "a private network namespace with loopback multicast is not available here";
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  const fs::path work = fs::temp_directory_path() / ("suma_loop_deployment_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string bin = SUMA_BIN;
  ASSERT_EQ(runQuiet(bin + " sim --out " + (work / "sim").string() + " --route block --speed 12 --scans 330"),
            0);
  const std::string seq = (work / "sim" / "sequences" / "00").string();
  ASSERT_EQ(runQuiet(bin + " run " + seq + " --out " + (work / "run").string() + " --gnss-factors auto"), 0);

  {
    std::ofstream y(work / "deploy.yaml");
    y << "lcm: \"" << kUrl << "\"\nrestart: {max_restarts: 3, backoff_initial_s: 0.5, backoff_max_s: 2}\n"
      << "processes:\n"
      << "  - {name: graph, args: [graph, --journal, " << (work / "g.jnl").string() << "], daemon: true}\n"
      << "  - {name: odometry, args: [odometry, --out, " << (work / "o").string()
      << ", --lossless, --graph-timeout, 60, --gnss-factors, auto], restart: false}\n"
      << "  - {name: driver, args: [driver, " << seq << ", --lossless], restart: false}\n";
  }
  lcm::LCM bus(kUrl);
  ASSERT_TRUE(bus.good());
  GraphWatch watch;
  bus.subscribe(suma::ipc::kStatusChannel, &GraphWatch::on, &watch);
  std::atomic<bool> stop{false};
  std::atomic<pid_t> graph_pid{-1};
  std::atomic<bool> killed{false};
  std::thread watcher([&] {
    while (!stop) {
      bus.handleTimeout(50);
      if (!killed && graph_pid > 0 && watch.edges_held >= 260) {
        ::kill(graph_pid, SIGKILL);
        killed = true;
      }
    }
  });
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t up = ::fork();
  if (up == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::execl(SUMA_BIN, SUMA_BIN, "up", (work / "deploy.yaml").c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string out, partial;
  const std::regex started(R"(\[up\] started graph \(pid ([0-9]+)\))");
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof(buf))) > 0) {
    partial.append(buf, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = partial.find('\n')) != std::string::npos) {
      const std::string line = partial.substr(0, nl);
      out += line + "\n";
      partial.erase(0, nl + 1);
      std::smatch m;
      if (graph_pid < 0 && std::regex_search(line, m, started))
        graph_pid = static_cast<pid_t>(std::stol(m[1]));
    }
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(up, &status, 0);
  stop = true;
  watcher.join();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  ASSERT_TRUE(killed) << "the graph never held 260 edges: " << out;
  EXPECT_NE(out.find("[up] graph was killed by signal 9; restart 1"), std::string::npos) << out;

  const std::string run_report = suma::test::readWholeFile(work / "run" / "report.json");
  const std::string report = suma::test::readWholeFile(work / "o" / "report.json");
  // The same loops: as many verified as suma run's, as many loop edges.
  EXPECT_EQ(counter(report, "confirmed"), counter(run_report, "confirmed")) << report;
  EXPECT_EQ(counter(report, "loop_edges"), counter(run_report, "loop_edges")) << report;
  EXPECT_GE(std::stol(counter(report, "confirmed")), 1) << "the drive must close its loop";
  // No edge lost: every edge sent was acknowledged, and the graph held all of them at its stop.
  const std::string sent = counter(report, "edges_sent");
  EXPECT_EQ(counter(report, "edges_unacknowledged"), "0") << report;
  EXPECT_EQ(std::stol(counter(report, "edges_acked_seq")) + 1, std::stol(sent)) << report;
  EXPECT_NE(out.find("[graph] suma graph: stopped: " + sent + " edges held"), std::string::npos) << out;
  EXPECT_GT(std::stol(counter(report, "edges_resent")), 0) << "the restarted graph asked for what it missed";
  // ATE within 10 % of suma run's.
  const auto gt = suma::io::readKittiPoses((work / "run" / "ground_truth_kitti_poses.txt").string());
  const double ate_run =
      suma::eval::computeAte(suma::io::readKittiPoses((work / "run" / "poses_kitti.txt").string()), gt)
          .rmse_m;
  const double ate_dep =
      suma::eval::computeAte(suma::io::readKittiPoses((work / "o" / "poses_kitti.txt").string()), gt).rmse_m;
  std::printf("block drive: ATE suma run %.4f m, deployment with the graph killed and restarted %.4f m\n",
              ate_run, ate_dep);
  EXPECT_LE(ate_dep, 1.1 * ate_run);
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
