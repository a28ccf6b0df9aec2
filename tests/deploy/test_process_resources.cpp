// The resource counts every deployment process puts in its status (rss_kib, open_fds, threads,
// heap_in_use_kib;
// docs/reliability.md, "Long soak"): they follow what the process really holds, and they travel in
// status_t's named counters, so a decoder that knows nothing of them still reads the message.
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include <unistd.h>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "suma/deploy/driver_node.hpp"
#include "suma/deploy/graph_node.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/ipc/graph_codec.hpp"

namespace suma::deploy {

namespace {

namespace fs = std::filesystem;

std::int64_t counter(const status_t& s, const std::string& name) {
  for (int i = 0; i < s.num_counters; ++i) {
    if (s.counter_names[i] == name) return s.counter_values[i];
  }
  ADD_FAILURE() << "status of '" << s.process << "' has no counter " << name;
  return -2;
}

}  // namespace

TEST(ProcessResources, FollowsDescriptorsThreadsAndResidentMemory) {
  const ProcessResources base = readProcessResources();
  ASSERT_GT(base.open_fds, 2);  // stdin, stdout, stderr at least
  ASSERT_GE(base.threads, 1);
  ASSERT_GT(base.rss_kib, 1000);
  ASSERT_GT(base.heap_in_use_kib, 0);  // glibc 2.36 on Debian 12

  std::vector<int> fds;
  for (int i = 0; i < 10; ++i) fds.push_back(::open("/dev/null", O_RDONLY | O_CLOEXEC));
  EXPECT_EQ(readProcessResources().open_fds, base.open_fds + 10);
  for (const int fd : fds) ::close(fd);
  EXPECT_EQ(readProcessResources().open_fds, base.open_fds) << "a closed descriptor is still counted";

  std::mutex m;
  std::condition_variable cv;
  bool go = false;
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i) {
    threads.emplace_back([&] {
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return go; });
    });
  }
  EXPECT_EQ(readProcessResources().threads, base.threads + 3);
  {
    std::lock_guard<std::mutex> lock(m);
    go = true;
  }
  cv.notify_all();
  for (auto& t : threads) t.join();
  EXPECT_EQ(readProcessResources().threads, base.threads);

  // 64 MiB written (so resident), then given back.
  const std::size_t bytes = 64u << 20;
  auto* block = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, bytes);
  const ProcessResources held = readProcessResources();
  const std::int64_t with = held.rss_kib;
  EXPECT_GE(with - base.rss_kib, 60 * 1024)
      << "64 MiB touched: RSS " << base.rss_kib << " -> " << with << " KiB";
  EXPECT_GE(held.heap_in_use_kib - base.heap_in_use_kib, 64 * 1024) << "64 MiB allocated";
  volatile char keep = block[bytes / 2];
  (void)keep;
  std::free(block);  // glibc returns a block this large to the system at once (mmap threshold)
  const ProcessResources after = readProcessResources();
  EXPECT_LT(after.rss_kib - base.rss_kib, 16 * 1024);
  EXPECT_LT(std::abs(after.heap_in_use_kib - base.heap_in_use_kib), 1024) << "64 MiB given back";
}

TEST(ProcessResources, InTheStatusAndReadByAnyDecoder) {
  const fs::path journal =
      fs::temp_directory_path() / ("suma_test_" + std::to_string(::getpid()) + "_resources.jnl");
  fs::remove(journal);
  lcm::LCM bus("memq://");
  GraphNodeOptions o;
  o.journal_path = journal.string();
  GraphNode node(bus, o);
  const ProcessResources now = readProcessResources();
  const status_t s = node.status();
  EXPECT_EQ(counter(s, "open_fds"), now.open_fds);
  EXPECT_EQ(counter(s, "threads"), now.threads);
  EXPECT_NEAR(static_cast<double>(counter(s, "rss_kib")), static_cast<double>(now.rss_kib), 4096.0);
  EXPECT_NEAR(static_cast<double>(counter(s, "heap_in_use_kib")), static_cast<double>(now.heap_in_use_kib),
              1024.0);
  EXPECT_EQ(counter(s, "edges_held"), 0);  // the node's own counters as before

  // The wire: status_t is unchanged (named counters), so the new names decode with the old codec.
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(s.getEncodedSize()));
  ASSERT_GT(s.encode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
  const auto back = ipc::decode<status_t>(bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->counter_names, s.counter_names);
  EXPECT_EQ(back->counter_values, s.counter_values);
  fs::remove(journal);
}

// The soak's finding in the driver: every latency was kept for the stop line (8 bytes per pose,
// without bound in a live driver). Now the last 100 and a histogram: the same status and stop
// figures to within 1 %, in the same memory after a million poses as after ten.
TEST(DriverLatency, BoundedRecordGivesTheQuantilesWithinOnePercent) {
  LatencyRecord r;
  EXPECT_EQ(r.count(), 0u);
  EXPECT_EQ(r.quantile(0.5), 0.0);
  EXPECT_TRUE(r.recent().empty());
  std::vector<double> all;
  for (int i = 0; i < 1000000; ++i) {
    const double ms = 0.5 + 300.0 * std::fmod(0.6180339887 * i, 1.0) + (i % 1000 == 999 ? 2500.0 : 0.0);
    r.add(ms);
    all.push_back(ms);
  }
  EXPECT_EQ(r.count(), 1000000u);
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  for (const double p : {0.0, 0.05, 0.5, 0.95, 0.999, 1.0}) {
    const double exact = sorted[static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1))];
    EXPECT_NEAR(r.quantile(p), exact, 0.01 * exact) << "p = " << p;
  }
  EXPECT_EQ(r.max(), sorted.back());
  const std::vector<double> recent = r.recent();
  ASSERT_EQ(recent.size(), 100u);
  EXPECT_TRUE(std::equal(recent.begin(), recent.end(), all.end() - 100)) << "the last 100, oldest first";
  r.add(-1.0);  // a clock that stepped back counts as 0, never as a bin below the first
  EXPECT_EQ(r.count(), 1000001u);
  EXPECT_EQ(r.recent().back(), 0.0);
}

}  // namespace suma::deploy
