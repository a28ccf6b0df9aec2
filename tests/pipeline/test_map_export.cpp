// map.ply export (streamed: GPU chunks, then host groups, spilled ones read back) against the map's
// own content, and the same bytes whatever the host memory budget.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/mapping/surfel_map.hpp"
#include "suma/pipeline/map_export.hpp"

namespace suma::pipeline {
namespace {

using mapping::GpuSurfel;
using test::GpuTest;

struct Ply {
  std::size_t count = 0;
  std::vector<char> body;
};

Ply readPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  Ply ply;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) ply.count = std::stoul(line.substr(15));
  }
  ply.body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return ply;
}

// A map of `gpu` live slots (every third one dead) and `host` surfels over 40 poses.
void fill(mapping::SurfelMap& map, std::uint32_t gpu, std::uint32_t host) {
  for (std::uint32_t id = 0; id < 40; ++id) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.5 * id, -0.25 * id, 0.01 * id);
    T.linear() = Eigen::AngleAxisd(0.01 * id, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    map.setPose(id, T);
  }
  auto surfel = [](std::uint32_t i, bool alive) {
    GpuSurfel s{};
    s.position = {float(i % 97), float(i % 13) - 6.0f, 0.001f * float(i), 0.05f + 0.001f * float(i % 50)};
    s.normal = {0.0f, 0.6f, 0.8f, float(i % 5) - 1.0f};
    s.pose_id = i % 40;
    s.created = s.pose_id;
    s.updated = s.pose_id + 2;
    s.flags = alive ? SUMA_SURFEL_ALIVE : 0u;
    return s;
  };
  std::vector<GpuSurfel> slots, held;
  for (std::uint32_t i = 0; i < gpu; ++i) slots.push_back(surfel(i, i % 3 != 0));
  for (std::uint32_t i = 0; i < host; ++i) held.push_back(surfel(gpu + i, true));
  map.append(slots);
  map.hostStore().add(held);
}

TEST_F(GpuTest, MapPlyHoldsEveryLiveSurfelInTheWorldFrame) {
  // More GPU slots than one download chunk (262,144), and a host store that spills.
  const std::uint32_t gpu = 300'000, host = 20'000;
  mapping::MapConfig in_memory, spilling;
  in_memory.capacity = spilling.capacity = gpu;
  in_memory.host_memory_mib = 0.0;  // no limit
  spilling.host_memory_mib = 0.1;   // about 2,200 surfels in memory, the rest in the spill file
  mapping::SurfelMap a(ctx(), in_memory), b(ctx(), spilling);
  fill(a, gpu, host);
  fill(b, gpu, host);
  ASSERT_GT(b.hostStore().spilledBytes(), 0u);
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_map_export";
  std::filesystem::create_directories(dir);
  const std::size_t na = writeSurfelPly((dir / "a.ply").string(), a);
  const std::size_t nb = writeSurfelPly((dir / "b.ply").string(), b);
  const std::size_t live = gpu - (gpu + 2) / 3 + host;
  EXPECT_EQ(na, live);
  EXPECT_EQ(nb, live);
  const Ply pa = readPly((dir / "a.ply").string()), pb = readPly((dir / "b.ply").string());
  EXPECT_EQ(pa.count, live);
  ASSERT_EQ(pa.body.size(), live * 40);
  EXPECT_TRUE(pa.body == pb.body) << "the spill file changes nothing";
  // Record k is surfel k of download() (GPU slots in order, then host groups), in the world frame.
  const std::vector<GpuSurfel> all = a.download();
  ASSERT_EQ(all.size(), live);
  for (std::size_t k = 0; k < all.size(); k += 997) {
    float rec[8];
    std::uint32_t created = 0, updated = 0;
    std::memcpy(rec, pa.body.data() + k * 40, 32);
    std::memcpy(&created, pa.body.data() + k * 40 + 32, 4);
    std::memcpy(&updated, pa.body.data() + k * 40 + 36, 4);
    const GpuSurfel& s = all[k];
    const Eigen::Vector3d p = a.pose(s.pose_id) * Eigen::Vector3d(s.position.x, s.position.y, s.position.z);
    EXPECT_NEAR(rec[0], p.x(), 1e-4);
    EXPECT_NEAR(rec[1], p.y(), 1e-4);
    EXPECT_NEAR(rec[2], p.z(), 1e-4);
    EXPECT_EQ(rec[6], s.position.w);
    EXPECT_EQ(rec[7], s.normal.w);
    EXPECT_EQ(created, s.created);
    EXPECT_EQ(updated, s.updated);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace suma::pipeline
