// `suma graph` as a real process over udpm inside a private network namespace: killed with SIGKILL
// in the middle of a drive and restarted, it loses no edge (the journal holds every one, in order).
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <sched.h>
#include <signal.h>

#include "suma/deploy/edge_journal.hpp"
#include "suma/deploy/lcm_graph_link.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "test_data.hpp"

namespace suma::deploy {

namespace {

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";

pid_t startGraph(const std::string& journal) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(SUMA_BIN, SUMA_BIN, "graph", "--lcm", kUrl, "--journal", journal.c_str(), "--quiet",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

template <class Pred>
bool waitFor(Pred pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

}  // namespace

TEST(GraphProcess, KilledWithSigkillAndRestartedLosesNoEdge) {
  // Locally the test skips where it cannot run; with CI=true (root, iproute2 installed by
  // tools/suma) that is a failure.
  if (::unshare(CLONE_NEWNET) != 0) {
    const char* why =
        "a private network namespace is not permitted here (unshare -n needs root or CAP_SYS_ADMIN)";
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why << ": the udpm process test runs only where it is";
  }
  if (std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") !=
      0) {
    const char* why = "cannot set up loopback multicast in the namespace (is iproute2 installed?)";
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  const std::string journal =
      (std::filesystem::temp_directory_path() / ("suma_graph_process_" + std::to_string(::getpid()) + ".jnl"))
          .string();
  std::filesystem::remove(journal);

  lcm::LCM bus(kUrl);
  ASSERT_TRUE(bus.good());
  LcmGraphLinkOptions lo;
  lo.resend_timeout_s = 0.3;
  LcmGraphLink link(bus, lo);
  std::atomic<bool> stop{false};
  std::thread handler([&] {
    while (!stop) bus.handleTimeout(20);
  });

  pid_t graph = startGraph(journal);
  ASSERT_GT(graph, 0);
  const int n = 300;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::int64_t edges = 0;
  for (int k = 0; k < n; ++k) {
    link.addPose(static_cast<std::uint32_t>(k), 0.1 * k, T);
    if (k > 0) {
      PoseGraphEdge e;
      e.from = static_cast<std::uint32_t>(k - 1);
      e.to = static_cast<std::uint32_t>(k);
      Eigen::Isometry3d inc = Eigen::Isometry3d::Identity();
      inc.translation().x() = 1.0;
      inc.linear() = Eigen::AngleAxisd(2 * M_PI / 100, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      e.T_from_to = inc;
      e.information = Matrix6d::Identity() * 1e4;
      link.addEdge(e);
      ++edges;
      T = T * inc;
      if (k % 100 == 0) {  // back where the circle started: a loop to the first lap
        PoseGraphEdge l = e;
        l.kind = PoseGraphEdge::Kind::Loop;
        l.from = static_cast<std::uint32_t>(k - 100);
        l.to = static_cast<std::uint32_t>(k);
        l.T_from_to = Eigen::Isometry3d::Identity();
        link.addEdge(l);
        ++edges;
      }
    }
    link.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (k == n / 2) {
      ::kill(graph, SIGKILL);
      int status = 0;
      ::waitpid(graph, &status, 0);
      EXPECT_TRUE(WIFSIGNALED(status));
    }
    if (k == 3 * n / 4) graph = startGraph(journal);
  }
  const bool all = waitFor(
      [&] {
        link.poll();
        return link.unacknowledged() == 0 && link.stats().acked_seq == edges - 1;
      },
      30.0);
  EXPECT_TRUE(all) << link.unacknowledged() << " edges unacknowledged, acked " << link.stats().acked_seq;
  EXPECT_GT(link.stats().edges_resent, 0u);  // what the dead process missed
  ::kill(graph, SIGTERM);
  int status = 0;
  ::waitpid(graph, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  stop = true;
  handler.join();
  EXPECT_GE(link.stats().corrections_received, 1u);  // the loops were optimised and published

  std::int64_t expect = 0;
  bool in_order = true;
  EdgeJournal j(journal, [&](std::uint8_t type, const std::vector<std::uint8_t>& payload) {
    if (type != 1) return;
    const auto m = ipc::decode<pose_graph_edge_t>(payload.data(), payload.size());
    in_order = in_order && m && m->seq == expect;
    ++expect;
  });
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expect, edges) << "edges in the journal";
  EXPECT_EQ(j.replay().torn, 0u);
  std::filesystem::remove(journal);
}

}  // namespace suma::deploy
