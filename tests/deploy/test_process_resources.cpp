// The resource counts every deployment process puts in its status (rss_kib, open_fds, threads,
// heap_in_use_kib;
// docs/reliability.md, "Long soak"): they follow what the process really holds, and they travel in
// status_t's named counters, so a decoder that knows nothing of them still reads the message.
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

}  // namespace suma::deploy
