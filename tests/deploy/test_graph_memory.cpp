// What the graph process holds per pose (issue 18, the long soak; docs/reliability.md "Long soak",
// docs/decisions.md 98-): a GraphNode on memq:// fed a long drive edge by edge as `suma odometry`
// sends it (an odometry edge per scan, a loop of 5 edges every 200 scans from the second lap on, back
// to the same place 1,000 scans before), the heap malloc holds (mallinfo2) measured with the optimiser idle
// at the middle and at the end, with the malloc policy `suma graph` runs under (useFixedMallocThresholds).
// The pose graph holds every pose and edge, so its memory grows with the drive: the test bounds the growth
// per pose held, of the heap and of RSS (decisions 99, 100). Measured (lavapipe machine, 2 cores):
// heap 4.9 KB per pose before decision 99 (each edge held three times), 3.9-4.0 KB after; RSS 6-7.9
// KB per pose with glibc's dynamic mmap threshold, 4.0-4.2 KB with the fixed one.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "suma/deploy/graph_node.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace suma::deploy {

namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d pose(int k) {
  // A 1,000-scan lap on a circle (1 m per scan): later laps revisit the first.
  const double a = 2.0 * M_PI * (k % 1000) / 1000.0, r = 1000.0 / (2.0 * M_PI);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.01 * (k % 7));
  T.linear() = Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

Matrix6d information() {
  Matrix6d I = Matrix6d::Identity() * 1e4;
  I(2, 2) = 2e3;
  return I;
}

struct Feeder {
  lcm::LCM& bus;
  GraphNode& node;
  std::int64_t seq = 0;

  void send(std::uint32_t from, std::uint32_t to, PoseGraphEdge::Kind kind) {
    ipc::WireEdge w;
    w.seq = seq++;
    w.utime = 1000 * w.seq;
    w.edge.from = from;
    w.edge.to = to;
    w.edge.kind = kind;
    w.edge.T_from_to = pose(static_cast<int>(from)).inverse() * pose(static_cast<int>(to));
    w.edge.information = information();
    w.T_world_from = pose(static_cast<int>(from));
    const pose_graph_edge_t m = ipc::toMessage(w);
    bus.publish(ipc::kEdgeChannel, &m);
    while (bus.handleTimeout(0) > 0) {
    }
  }
  // Scans from..to-1 (scan 0 enters with the first edge), a loop every 200 scans.
  void drive(int from, int to) {
    for (int k = from; k < to; ++k) {
      send(static_cast<std::uint32_t>(k - 1), static_cast<std::uint32_t>(k), PoseGraphEdge::Kind::Odometry);
      if (k >= 1004 && k % 200 == 4) {
        for (int j = 0; j < 5; ++j) {
          send(static_cast<std::uint32_t>(k - 1000 + j), static_cast<std::uint32_t>(k - 4 + j),
               PoseGraphEdge::Kind::Loop);
        }
      }
      node.poll();
      while (bus.handleTimeout(0) > 0) {
      }
    }
  }
  std::int64_t settledHeapKib() {
    node.finish();
    while (bus.handleTimeout(0) > 0) {
    }
    return readProcessResources().heap_in_use_kib;
  }
};

}  // namespace

TEST(GraphMemory, HeapPerPoseHeldIsBounded) {
  const fs::path journal =
      fs::temp_directory_path() / ("suma_test_mem_" + std::to_string(::getpid()) + ".jnl");
  fs::remove(journal);
  ASSERT_TRUE(useFixedMallocThresholds());
  lcm::LCM bus("memq://");
  ASSERT_TRUE(bus.good());
  constexpr int kHalf = 2000, kEnd = 4000;
  {
    GraphNodeOptions o;
    o.journal_path = journal.string();
    GraphNode node(bus, o);
    Feeder f{bus, node};
    f.drive(1, kHalf);
    const std::int64_t mid = f.settledHeapKib();
    const std::int64_t rss_mid = readProcessResources().rss_kib;
    f.drive(kHalf, kEnd);
    const std::int64_t end = f.settledHeapKib();
    const std::int64_t rss_end = readProcessResources().rss_kib;
    ASSERT_EQ(node.numPoses(), static_cast<std::size_t>(kEnd));
    ASSERT_GE(mid, 0) << "no mallinfo2";
    const double per_pose = (end - mid) * 1024.0 / (kEnd - kHalf);
    const double rss_per_pose = (rss_end - rss_mid) * 1024.0 / (kEnd - kHalf);
    std::printf(
        "graph node: heap in use %lld KiB at %d poses, %lld KiB at %d: %.0f bytes per pose; "
        "RSS %lld -> %lld KiB: %.0f bytes per pose; %llu corrections published\n",
        static_cast<long long>(mid), kHalf, static_cast<long long>(end), kEnd, per_pose,
        static_cast<long long>(rss_mid), static_cast<long long>(rss_end), rss_per_pose,
        static_cast<unsigned long long>(node.stats().corrections_published));
    RecordProperty("heap_bytes_per_pose", static_cast<int>(per_pose));
    RecordProperty("rss_bytes_per_pose", static_cast<int>(rss_per_pose));
    // What the graph needs per pose: its edge (432 bytes) once, the estimate in the optimiser, the
    // node and the graph (3 x 128), the Hessian's blocks twice (undamped and damped, ~1.1 KB), the
    // supernodal factor (~1.2 KB) and the optimisation's copies: ~4 KB measured. The bound leaves
    // 15 % over that; a second copy of every edge (before decision 99) exceeds it.
    EXPECT_LE(per_pose, 4608.0) << "heap per pose held";
    // RSS follows the heap: freed factors and arrays go back to the system (decision 100).
    EXPECT_LE(rss_per_pose, 1.3 * per_pose + 256.0) << "RSS per pose held";
  }
  fs::remove(journal);
}

}  // namespace suma::deploy
