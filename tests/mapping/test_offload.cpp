// Paper step 5, bounded memory: the active area. OffloadPass against offloadCpu (bit-exact), and a
// synthetic drive that leaves the area and comes back: surfels move to host memory when their
// creating pose is far, come back unchanged when the sensor returns, nothing is lost, pose
// corrections move host-held surfels too, capacity is respected and the result is deterministic.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "map_fixture.hpp"
#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/mapping/mapping_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::mapping {

namespace {

using test::GpuTest;

using test_support::asSet;
using test_support::at;
// A drive through the courtyard (60 x 24 m) with a small active area, compaction split from the
// update so that each compaction can be checked on its own.
using Drive = test_support::MapFixture;

bool sameBytes(const GpuSurfel& a, const GpuSurfel& b) { return std::memcmp(&a, &b, sizeof(GpuSurfel)) == 0; }

bool sameBytes(const std::vector<GpuSurfel>& a, const std::vector<GpuSurfel>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(GpuSurfel)) == 0);
}

// Small area for the 60 m courtyard: poses more than 15 m (12 + 3) away leave, within 12 m return.
MapConfig smallArea() {
  MapConfig c;
  c.active_area_radius_m = 12.0;
  c.offload_hysteresis_m = 3.0;
  c.compact_every = 2;
  c.offload_every_scans = 2;
  c.active_window_scans = 3;
  return c;
}

// Out along the courtyard's long axis and back: x = -20 .. +20 .. -20 in 5 m steps.
std::vector<Eigen::Isometry3d> route() {
  std::vector<Eigen::Isometry3d> r;
  for (int i = 0; i <= 8; ++i) r.push_back(at(-20.0 + 5.0 * i, 0.5 * (i % 2)));
  for (int i = 7; i >= 0; --i) r.push_back(at(-20.0 + 5.0 * i, -0.5 * (i % 2), 0.05));
  return r;
}

}  // namespace

// The host store on its own: a budget of 10 surfels spills the oldest groups to the file, and
// every access (group, take, put, forEach, all) sees the same surfels as with no budget.
TEST(HostSurfelStore, SpillsTheOldestGroupsAndReadsThemBack) {
  std::vector<GpuSurfel> in;
  for (std::uint32_t i = 0; i < 60; ++i) {
    GpuSurfel s{};
    s.position = {float(i), 0.5f * float(i), -float(i), 0.1f};
    s.pose_id = (i * 7) % 6;  // six groups, interleaved
    s.flags = SUMA_SURFEL_ALIVE;
    s.updated = i;
    in.push_back(s);
  }
  HostSurfelStore unlimited, bounded(10 * sizeof(GpuSurfel));
  unlimited.add(in);
  bounded.add(in);
  EXPECT_EQ(bounded.size(), 60u);
  // Groups hold exactly their payload (no doubling slack): 60 surfels plus the bookkeeping.
  EXPECT_EQ(unlimited.reservedBytes(),
            60 * sizeof(GpuSurfel) + 6 * (sizeof(std::vector<GpuSurfel>) + 4 * sizeof(void*)));
  EXPECT_LE(bounded.memoryBytes(), 10 * sizeof(GpuSurfel));
  EXPECT_EQ(bounded.spilledBytes(), 60 * sizeof(GpuSurfel) - bounded.memoryBytes());
  EXPECT_GE(bounded.spillFileBytes(), bounded.spilledBytes());
  EXPECT_EQ(bounded.poseIds(), unlimited.poseIds());
  EXPECT_TRUE(sameBytes(bounded.all(), unlimited.all()));
  for (std::uint32_t id = 0; id < 6; ++id) {
    EXPECT_EQ(bounded.groupSize(id), 10u);
    EXPECT_TRUE(sameBytes(bounded.group(id), unlimited.group(id))) << "group " << id;
  }
  // A spilled group that grows comes back to memory whole; take and put keep the counts.
  std::vector<GpuSurfel> more(in.begin(), in.begin() + 1);  // pose 0, the oldest: spilled
  bounded.add(more);
  unlimited.add(more);
  EXPECT_TRUE(sameBytes(bounded.group(0), unlimited.group(0)));
  std::vector<GpuSurfel> g2 = bounded.take(2);
  EXPECT_TRUE(sameBytes(g2, unlimited.take(2)));
  EXPECT_EQ(bounded.groupSize(2), 0u);
  g2.resize(4);
  bounded.put(2, g2);
  unlimited.put(2, g2);
  EXPECT_EQ(bounded.size(), unlimited.size());
  std::vector<std::uint32_t> order;
  bounded.forEach([&](std::uint32_t id, const GpuSurfel* surfels, std::size_t n) {
    order.push_back(id);
    EXPECT_TRUE(sameBytes(std::vector<GpuSurfel>(surfels, surfels + n), unlimited.group(id)));
  });
  EXPECT_EQ(order, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_LE(bounded.memoryBytes(), 10 * sizeof(GpuSurfel));
}

// Groups that go back and forth between memory and the file (a drive that keeps returning to the
// same places) reuse the file's space: on the simulated KITTI 00 drive the file once grew to 3.1 GiB
// while about 0.3 GiB was spilled at a time.
TEST(HostSurfelStore, SpillFileReusesTheSpaceOfGroupsReadBack) {
  std::vector<GpuSurfel> in;
  for (std::uint32_t i = 0; i < 80; ++i) {
    GpuSurfel s{};
    s.position = {float(i), 1.0f, 2.0f, 0.1f};
    s.pose_id = i % 8;  // eight groups of 10
    s.flags = SUMA_SURFEL_ALIVE;
    s.updated = i;
    in.push_back(s);
  }
  HostSurfelStore unlimited, bounded(20 * sizeof(GpuSurfel));
  unlimited.add(in);
  bounded.add(in);
  const std::size_t group_bytes = 10 * sizeof(GpuSurfel);
  std::size_t most_spilled = bounded.spilledBytes();
  for (int cycle = 0; cycle < 200; ++cycle) {
    // Take an old group (read back from the file), change its size, put it back (now the newest
    // in memory: another group spills), and grow a spilled one (read back whole, re-spilled).
    const std::uint32_t id = static_cast<std::uint32_t>(cycle % 6);
    std::vector<GpuSurfel> g = bounded.take(id);
    ASSERT_TRUE(sameBytes(g, unlimited.take(id))) << "cycle " << cycle;
    g.resize(cycle % 3 == 0 ? 10 : (cycle % 3 == 1 ? 7 : 13), g.front());
    bounded.put(id, g);
    unlimited.put(id, g);
    const std::vector<GpuSurfel> one(1, g.front());
    bounded.add(one);
    unlimited.add(one);
    most_spilled = std::max(most_spilled, bounded.spilledBytes());
    // The file never holds more than the most ever spilled at once (decision 98).
    ASSERT_LE(bounded.spillFileBytes(), bounded.spilledPeakBytes()) << "cycle " << cycle;
  }
  EXPECT_TRUE(sameBytes(bounded.all(), unlimited.all()));
  for (const std::uint32_t id : unlimited.poseIds())
    EXPECT_TRUE(sameBytes(bounded.group(id), unlimited.group(id)));
  // Appending every spill would have written over 400 groups; reuse keeps the file within the most
  // spilled at once.
  EXPECT_GE(bounded.spilledPeakBytes(), most_spilled);
  EXPECT_LE(bounded.spillFileBytes(), bounded.spilledPeakBytes())
      << "file " << bounded.spillFileBytes() << " B, most spilled " << bounded.spilledPeakBytes() << " B";
  EXPECT_LE(bounded.spilledPeakBytes(), most_spilled + 2 * group_bytes);
  EXPECT_EQ(bounded.spillFileBytes(), bounded.spilledBytes() + bounded.spillFileFreeBytes());
}

// Groups of every size leaving and returning in no order (a drive with moving vehicles: the
// soak's vehicles drive grew the file 4.4 MiB beyond 105 % of the most spilled with first fit):
// where no free range holds a group it is split over several, so the file never grows beyond
// the most spilled at once, and every group reads back as it went in.
TEST(HostSurfelStore, SpillFileNeverExceedsTheMostSpilledAtOnce) {
  HostSurfelStore unlimited, bounded(40 * sizeof(GpuSurfel));
  std::uint32_t seed = 12345;
  const auto next = [&](std::uint32_t n) {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) % n;
  };
  std::uint32_t next_id = 0;
  std::vector<std::uint32_t> live;
  std::size_t most_spilled = 0;  // after each call: the most within it too (spills only grow it)
  for (int step = 0; step < 3000; ++step) {
    if (live.size() < 30 || next(3) != 0) {  // a new scan's group, 1-60 surfels
      std::vector<GpuSurfel> g(1 + next(60));
      for (std::size_t i = 0; i < g.size(); ++i) {
        g[i].pose_id = next_id;
        g[i].position = {float(step), float(i), 0.0f, 1.0f};
        g[i].flags = SUMA_SURFEL_ALIVE;
      }
      bounded.add(g);
      unlimited.add(g);
      live.push_back(next_id++);
    } else {  // an old group returns (read back), part of it goes out again later
      const std::size_t k = next(static_cast<std::uint32_t>(live.size()));
      const std::uint32_t id = live[k];
      std::vector<GpuSurfel> g = bounded.take(id);
      ASSERT_TRUE(sameBytes(g, unlimited.take(id))) << "step " << step << ", group " << id;
      if (g.size() > 1 && next(2) == 0) {
        g.resize(g.size() / 2);
        bounded.put(id, g);
        unlimited.put(id, g);
      } else {
        live.erase(live.begin() + static_cast<std::ptrdiff_t>(k));
      }
    }
    most_spilled = std::max(most_spilled, bounded.spilledBytes());
    ASSERT_EQ(bounded.spilledPeakBytes(), most_spilled) << "step " << step;
    ASSERT_LE(bounded.spillFileBytes(), most_spilled) << "step " << step;
    ASSERT_EQ(bounded.spillFileBytes(), bounded.spilledBytes() + bounded.spillFileFreeBytes());
  }
  EXPECT_GT(bounded.spilledPeakBytes(), 1000 * sizeof(GpuSurfel));
  EXPECT_TRUE(sameBytes(bounded.all(), unlimited.all()));
  for (const std::uint32_t id : unlimited.poseIds())
    ASSERT_TRUE(sameBytes(bounded.group(id), unlimited.group(id))) << "group " << id;
}

TEST(HostSurfelStore, UnwritableTempDirectoryIsAClearError) {
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", "/nonexistent/suma-test", 1);
  HostSurfelStore bounded(sizeof(GpuSurfel));
  std::vector<GpuSurfel> two(2);
  two[1].pose_id = 1;
  try {
    bounded.add(two);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/suma-test"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("map.host_memory_mib"), std::string::npos) << e.what();
  }
  if (old) {
    ::setenv("TMPDIR", saved.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
}

TEST_F(GpuTest, NegativeHostMemoryBudgetIsAConfigError) {
  MapConfig config;
  config.host_memory_mib = -1.0;
  try {
    SurfelMap map(ctx(), config);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("map.host_memory_mib"), std::string::npos) << e.what();
  }
}

// OffloadPass on its own against offloadCpu on synthetic slots: every live/dead/far/active mix,
// listed and unlisted blocks, a partial last block, tiny counts. The moved surfels and every slot
// after the pass are byte-identical to the CPU's; a listed block's bounds are rebuilt exactly from
// the surfels that stayed, an unlisted block's are not touched.
TEST_F(GpuTest, OffloadPassMatchesCpu) {
  const std::uint32_t n = 70000, poses = 300;
  std::vector<GpuSurfel> slots(n);
  std::uint32_t state = 987654u;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  std::vector<std::uint32_t> far(poses);
  for (auto& f : far) f = (next() >> 9) % 3 == 0 ? 1u : 0u;
  for (std::uint32_t i = 0; i < n; ++i) {
    GpuSurfel& s = slots[i];
    s.position = {float(i), float(next() % 1000), -1.0f, 0.1f};
    s.normal = {0.0f, 0.0f, 1.0f, float(next() % 7) - 2.0f};
    s.pose_id = (i / 97 + next() % 5) % (poses + 3);  // a few ids beyond the flag buffer: never far
    s.created = s.pose_id;
    s.updated = s.created + next() % 40;
    s.flags = (next() >> 7) % 4 == 0 ? 0u : SUMA_SURFEL_ALIVE;
  }
  MapConfig config;
  config.capacity = n;
  SurfelMap map(ctx(), config);
  gpu::Buffer far_buffer(ctx(), VkDeviceSize{poses} * 4, gpu::MemoryUsage::HostUpload, "far");
  far_buffer.uploadVector(far);
  const std::uint32_t all_blocks = (n + SUMA_WG_1D - 1) / SUMA_WG_1D;
  OffloadPass pass(ctx(), all_blocks);
  gpu::CommandBuffer cmd(ctx());
  const std::vector<std::uint32_t> marker(map.numBlocks(), 12345u);  // the bounds before each run
  std::size_t moved_total = 0;
  for (std::uint32_t count : {n, 256u * 37u + 5u, 256u, 255u, 1u, 0u}) {
    for (std::uint32_t active_since : {0u, 150u, 1000u}) {
      for (const bool every_block : {true, false}) {
        SCOPED_TRACE("count " + std::to_string(count) + " active_since " + std::to_string(active_since) +
                     (every_block ? " every block" : " every third block"));
        std::vector<std::uint32_t> blocks;
        for (std::uint32_t b = 0; b * SUMA_WG_1D < count; ++b) {
          if (every_block || b % 3 == 1 || (b + 1) * SUMA_WG_1D >= count) blocks.push_back(b);
        }
        map.surfels().uploadVector(slots);
        map.blockBounds().uploadVector(marker);
        map.blockOldest().uploadVector(marker);
        cmd.begin();
        pass.record(cmd, map.surfels(), count, blocks, far_buffer, poses, active_since, map.blockBounds(),
                    map.blockOldest());
        cmd.end();
        cmd.submitAndWait();
        std::vector<GpuSurfel> cpu_slots(slots.begin(), slots.begin() + count);
        const std::vector<GpuSurfel> cpu_moved = offloadCpu(cpu_slots, blocks, far, active_since);
        const OffloadPass::Counts c = pass.counts();
        ASSERT_EQ(c.moved, cpu_moved.size());
        EXPECT_TRUE(sameBytes(pass.moved(), cpu_moved));
        EXPECT_TRUE(sameBytes(map.surfels().downloadVector<GpuSurfel>(count), cpu_slots));
        std::uint32_t far_kept = 0;
        for (const std::uint32_t b : blocks) {
          for (std::uint32_t i = b * SUMA_WG_1D; i < std::min(count, (b + 1) * SUMA_WG_1D); ++i) {
            const GpuSurfel& s = cpu_slots[i];
            far_kept += (s.flags & SUMA_SURFEL_ALIVE) && s.pose_id < poses && far[s.pose_id] != 0;
          }
        }
        EXPECT_EQ(c.far_kept, far_kept);
        const auto bounds = map.blockBounds().downloadVector<std::uint32_t>(map.numBlocks());
        const auto oldest = map.blockOldest().downloadVector<std::uint32_t>(map.numBlocks());
        std::vector<char> listed(map.numBlocks(), 0);
        for (const std::uint32_t b : blocks) listed[b] = 1;
        for (std::uint32_t b = 0; b < map.numBlocks(); ++b) {
          std::uint32_t hi = 0, lo = SUMA_BLOCK_EMPTY;
          for (std::uint32_t i = b * SUMA_WG_1D; i < std::min(count, (b + 1) * SUMA_WG_1D); ++i) {
            if (!(cpu_slots[i].flags & SUMA_SURFEL_ALIVE)) continue;
            hi = std::max(hi, cpu_slots[i].updated);
            lo = std::min(lo, cpu_slots[i].created);
          }
          ASSERT_EQ(bounds[b], listed[b] ? hi : 12345u) << "block " << b;
          ASSERT_EQ(oldest[b], listed[b] ? lo : 12345u) << "block " << b;
        }
        if (count == n && active_since == 1000u && every_block) {
          EXPECT_GT(c.moved, n / 5);
          EXPECT_GT(n - c.moved, n / 3);
        }
        moved_total += c.moved;
      }
    }
  }
  ::testing::Test::RecordProperty("moved_total", std::to_string(moved_total));
  // A list longer than the pass takes is refused, not cut short.
  OffloadPass small(ctx(), 2);
  cmd.begin();
  EXPECT_THROW(small.record(cmd, map.surfels(), n, {0, 1, 2}, far_buffer, poses, 0, map.blockBounds(),
                            map.blockOldest()),
               Error);
  cmd.end();
}

// Within the area (the default 150 m), the offload compaction is the plain compaction: the same slots.
TEST_F(GpuTest, OffloadInsideTheAreaEqualsPlainCompaction) {
  const auto scene = sim::AnalyticScene::courtyard();
  MapConfig with = smallArea(), without = smallArea();
  with.active_area_radius_m = 150.0;
  without.active_area_radius_m = 0.0;
  Drive a(ctx(), with), b(ctx(), without);
  const auto r = route();
  for (std::size_t i = 0; i < 7; ++i) {
    const UpdateStats ca = a.compact(), cb = b.compact();
    EXPECT_EQ(ca.compacted, cb.compacted);
    EXPECT_EQ(ca.offloaded, 0u);
    a.update(scene, r[i]);
    b.update(scene, r[i]);
    ASSERT_EQ(a.map.size(), b.map.size());
    ASSERT_TRUE(sameBytes(a.slots(), b.slots())) << "scan " << i;
  }
  EXPECT_EQ(a.map.offloaded(), 0u);
}

TEST_F(GpuTest, DriveLeavesAreaAndComesBack) {
  const auto scene = sim::AnalyticScene::courtyard();
  const MapConfig config = smallArea();
  // The twin keeps at most 0.25 MiB (about 5,400 surfels) of its host store in memory and spills
  // the rest to disk: the same drive must give the same bytes.
  MapConfig spilling = config;
  spilling.host_memory_mib = 0.25;
  Drive d(ctx(), config), twin(ctx(), spilling);
  std::size_t peak_spilled = 0;
  const auto r = route();
  std::uint32_t offloaded = 0, returned = 0, offloads_leaving_holes = 0, offloads_visiting_part = 0;
  std::vector<GpuSurfel> pose0_on_host;  // scan 0's surfels as they left the GPU
  std::size_t peak_host = 0;
  bool corrected = false;
  const Eigen::Vector3d correction(0.0, 0.0, 0.5);
  for (std::size_t i = 0; i < r.size(); ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    const std::uint32_t slots_before = d.map.size();
    std::size_t live_before = 0;
    for (const GpuSurfel& s : d.slots()) live_before += (s.flags & SUMA_SURFEL_ALIVE) != 0;
    bool nothing_lost = false;
    const UpdateStats c = d.compact(&nothing_lost);
    twin.compact();
    if (c.compacted) {
      EXPECT_TRUE(nothing_lost) << "GPU + host live surfels changed in compaction";
      EXPECT_EQ(d.map.liveOnGpu(), live_before - c.offloaded + c.returned) << "slots before " << slots_before;
      // In place: the offload empties the slots it takes surfels from and moves nothing else, so
      // unless a compaction needed the room, the emptied slots are still in use (decision 112).
      if (c.offloaded > 0 && d.map.size() > d.map.liveOnGpu()) ++offloads_leaving_holes;
      // The offload visits only the blocks that can hold a movable surfel (a plain compaction in the
      // same call may still run over the rest).
      if (c.offloaded > 0 && c.offload_slots < slots_before) ++offloads_visiting_part;
      EXPECT_EQ(c.host_surfels, d.map.offloaded());
      EXPECT_EQ(c.host_bytes, d.map.offloaded() * sizeof(GpuSurfel));
    }
    offloaded += c.offloaded;
    returned += c.returned;
    peak_host = std::max(peak_host, d.map.offloaded());
    test_support::expectBlockBoundsHold(d.map, d.slots());  // rebuilt by the offload, raised by the return
    // Scan 0's surfels (x = -20) leave when the sensor is more than 15 m away.
    const HostSurfelStore& store = d.map.hostStore();
    if (store.groupSize(0) > 0 && pose0_on_host.empty()) {
      EXPECT_GT((d.map.pose(d.map.numPoses() - 1).translation() - d.map.pose(0).translation()).norm(), 15.0)
          << "offloaded only when far";
      for (const GpuSurfel& s : d.slots()) {
        ASSERT_FALSE((s.flags & SUMA_SURFEL_ALIVE) && s.pose_id == 0 &&
                     s.updated < d.updater.offloadActiveSince(d.next))
            << "an inactive surfel of a far pose stayed on the GPU";
      }
    }
    if (store.groupSize(0) > 0) pose0_on_host = store.group(0);  // the last state before the return
    // A pose-graph correction of scan 0 while its surfels are on the host: export moves them.
    if (!corrected && store.groupSize(0) > 0) {
      const auto before = d.map.download();
      Eigen::Isometry3d T0 = d.map.pose(0);
      T0.translation() += correction;
      d.map.setPose(0, T0);
      twin.map.setPose(0, T0);
      std::size_t seen = 0;
      for (const GpuSurfel& s : d.map.download()) {
        if (s.pose_id != 0) continue;
        ++seen;
        const Eigen::Vector3d p(s.position.x, s.position.y, s.position.z);
        EXPECT_LT(((d.map.pose(0) * p) - (T0 * p)).norm(), 1e-12);
      }
      std::size_t on_gpu = 0;
      for (const GpuSurfel& s : d.map.downloadGpu()) on_gpu += s.pose_id == 0;
      EXPECT_EQ(seen, on_gpu + store.groupSize(0)) << "export includes the host-held surfels";
      EXPECT_GT(store.groupSize(0), 1000u);
      EXPECT_EQ(before.size(), d.map.download().size());
      corrected = true;
    }
    d.update(scene, r[i]);
    twin.update(scene, r[i]);
    const HostSurfelStore& ts = twin.map.hostStore();
    peak_spilled = std::max(peak_spilled, ts.spilledBytes());
    EXPECT_LE(ts.memoryBytes(), ts.memoryBudgetBytes());
    EXPECT_EQ(ts.bytes(), store.bytes());
  }
  // One more compaction at the start point: everything within 12 m is back.
  d.compact();
  twin.compact();
  ::testing::Test::RecordProperty("offloaded", std::to_string(offloaded));
  ::testing::Test::RecordProperty("returned", std::to_string(returned));
  ::testing::Test::RecordProperty("peak_host", std::to_string(peak_host));
  std::cout << "offloaded " << offloaded << ", returned " << returned << ", peak host " << peak_host
            << ", host at the end " << d.map.offloaded() << ", GPU slots " << d.map.size() << "\n";
  ASSERT_FALSE(pose0_on_host.empty()) << "scan 0's surfels must leave the GPU";
  EXPECT_GT(offloads_leaving_holes, 0u) << "every offload moved the surfels that stayed";
  EXPECT_GT(offloads_visiting_part, 0u) << "every offload visited every slot";
  EXPECT_TRUE(corrected);
  EXPECT_GT(offloaded, 10000u);
  EXPECT_GT(returned, 10000u);
  EXPECT_EQ(d.map.hostStore().groupSize(0), 0u) << "back at x = -20: scan 0's surfels returned";
  EXPECT_GT(peak_spilled, 200'000u) << "the twin spilled part of its host store";
  // Returned unchanged: every surfel of scan 0 that was on the host is on the GPU again, bit for bit
  // (inactive surfels are neither updated nor removed), as one run in the host order. Some of scan
  // 0's surfels may never have left (kept active by far-away measurements of the end wall).
  std::vector<GpuSurfel> pose0_now;
  for (const GpuSurfel& s : d.slots()) {
    if ((s.flags & SUMA_SURFEL_ALIVE) && s.pose_id == 0) pose0_now.push_back(s);
  }
  const auto now = asSet(pose0_now), was = asSet(pose0_on_host);
  EXPECT_TRUE(std::includes(now.begin(), now.end(), was.begin(), was.end()))
      << pose0_now.size() << " on the GPU, " << pose0_on_host.size() << " were on the host";
  const auto all_now = d.slots();
  const auto first = std::search(all_now.begin(), all_now.end(), pose0_on_host.begin(), pose0_on_host.end(),
                                 [](const GpuSurfel& a, const GpuSurfel& b) { return sameBytes(a, b); });
  EXPECT_TRUE(first != all_now.end()) << "returned as one run, in order";
  // Still far poses stay on the host, near ones are all back.
  const Eigen::Vector3d sensor = d.map.pose(d.map.numPoses() - 1).translation();
  for (const std::uint32_t id : d.map.hostStore().poseIds()) {
    EXPECT_FALSE(withinRadius(d.map.pose(id), sensor, config.active_area_radius_m)) << "pose " << id;
  }
  // Deterministic: a second run of the same drive gives the same GPU slots and host store, and so
  // does a run whose host store spills to disk.
  EXPECT_TRUE(sameBytes(d.slots(), twin.slots()));
  EXPECT_TRUE(sameBytes(d.map.hostStore().all(), twin.map.hostStore().all()));
}

// A map too small to take the old map back: returns that do not fit stay on the host (reported),
// the GPU never exceeds its capacity and nothing is lost. What comes back is the nearest old map:
// every pose whose surfels returned is nearer to the sensor than every pose left waiting (decision
// 114), and the nearest waiting one's distance is reported.
TEST_F(GpuTest, ReturnRespectsCapacity) {
  const auto scene = sim::AnalyticScene::courtyard();
  MapConfig config = smallArea();
  config.capacity = 8 * 900 * 64 + 140000;  // 8 scans of headroom + 140,000: part of the old map fits
  Drive d(ctx(), config);
  const auto r = route();
  std::uint32_t deferred = 0, returned = 0, offloaded = 0, partial_returns = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    bool nothing_lost = false;
    std::map<std::uint32_t, std::size_t> held;
    for (const std::uint32_t id : d.map.hostStore().poseIds()) held[id] = d.map.hostStore().groupSize(id);
    const UpdateStats c = d.compact(&nothing_lost);
    if (c.compacted) {
      EXPECT_TRUE(nothing_lost) << "scan " << i;
    }
    if (c.return_deferred > 0) {
      const Eigen::Vector3d sensor = d.map.pose(d.map.numPoses() - 1).translation();
      double farthest_back = 0.0, nearest_waiting = 1e9;
      for (const auto& [id, n] : held) {
        const double dist = (d.map.pose(id).translation() - sensor).norm();
        if (dist > config.active_area_radius_m) continue;  // not near: neither returns nor waits
        if (d.map.hostStore().groupSize(id) < n) farthest_back = std::max(farthest_back, dist);
        if (d.map.hostStore().groupSize(id) == n) nearest_waiting = std::min(nearest_waiting, dist);
      }
      EXPECT_NEAR(c.return_deferred_nearest_m, nearest_waiting, 1e-9) << "scan " << i;
      if (c.returned > 0) {
        ++partial_returns;
        EXPECT_LE(farthest_back, nearest_waiting) << "scan " << i << ": a farther pose returned first";
      }
    }
    deferred += c.return_deferred;
    returned += c.returned;
    offloaded += c.offloaded;
    d.update(scene, r[i]);
    ASSERT_LE(d.map.size(), config.capacity);
  }
  std::cout << "offloaded " << offloaded << ", returned " << returned << ", deferred (sum over checks) "
            << deferred << ", host at the end " << d.map.offloaded() << "\n";
  EXPECT_GT(offloaded, 0u);
  EXPECT_GT(deferred, 0u) << "the old map must not fit";
  EXPECT_GT(partial_returns, 0u) << "no compaction returned part of the old map and deferred the rest";
  EXPECT_GT(d.map.offloaded(), 0u);
}

}  // namespace suma::mapping

namespace suma::mapping {

// The offload copies the whole map, so it runs every offload_every_scans scans (decision 97); the
// compactions between only check the returns. Out and back through the courtyard with a compaction
// every scan and an offload every third: surfels leave only at multiples of 3, some do leave and
// come back, and nothing is lost.
TEST_F(GpuTest, OffloadRunsOnItsPeriodReturnsAtEveryCompaction) {
  const auto scene = sim::AnalyticScene::courtyard();
  MapConfig config = smallArea();
  config.compact_every = 1;
  config.offload_every_scans = 3;
  Drive d(ctx(), config);
  const auto r = route();
  std::uint32_t offloaded = 0, returned = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    bool nothing_lost = false;
    const std::uint32_t scan = d.next;
    const UpdateStats c = d.compact(&nothing_lost);
    if (c.compacted) {
      EXPECT_TRUE(nothing_lost);
    }
    if (c.offloaded > 0) {
      EXPECT_EQ(scan % 3, 0u) << "an offload off its period";
    }
    offloaded += c.offloaded;
    returned += c.returned;
    d.update(scene, r[i]);
  }
  EXPECT_GT(offloaded, 0u);
  EXPECT_GT(returned, 0u);
}

// ... except while the map is more than half full: then every compaction offloads (the returning
// old map needs the room). A period that never comes (1,000 scans) on a map too small for the
// drive: offloads still happen, each with the map over half its capacity, and nothing is lost.
TEST_F(GpuTest, OffloadAtEveryCompactionWhileTheMapIsOverHalfFull) {
  const auto scene = sim::AnalyticScene::courtyard();
  MapConfig config = smallArea();
  config.compact_every = 1;
  config.offload_every_scans = 1000;
  config.capacity = 350000;  // the drive's map passes half of it (175,000) at the way back, far poses behind
  Drive d(ctx(), config);
  const auto r = route();
  std::uint32_t offloaded = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    bool nothing_lost = false;
    const std::uint32_t before = d.map.size();
    const UpdateStats c = d.compact(&nothing_lost);
    if (c.compacted) {
      EXPECT_TRUE(nothing_lost);
    }
    if (c.offloaded > 0) {
      EXPECT_GT(2ull * before, config.capacity) << "an offload off its period on a roomy map";
    }
    offloaded += c.offloaded;
    d.update(scene, r[i]);
  }
  EXPECT_GT(offloaded, 0u);
}

}  // namespace suma::mapping
