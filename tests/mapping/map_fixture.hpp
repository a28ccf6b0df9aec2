#pragma once
// A surfel map fed with synthetic scans of an analytic scene at their true poses: the fixture the
// mapping tests share. integrate() is one scan as the pipeline runs it (compaction when due, then
// the update); compact() and update() are its two halves, for tests that check each on its own.
#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "suma/gpu/commands.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::mapping::test_support {

inline Eigen::Isometry3d at(double x, double y, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 1.73);
  T.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return T;
}

/// The live surfels as a sorted multiset of byte strings: compares GPU + host content regardless of order.
inline std::vector<std::string> asSet(const std::vector<GpuSurfel>& v) {
  std::vector<std::string> out;
  out.reserve(v.size());
  for (const GpuSurfel& s : v) out.emplace_back(reinterpret_cast<const char*>(&s), sizeof(s));
  std::sort(out.begin(), out.end());
  return out;
}

/// Both block bounds of `map` hold for its slots in use (`slots`, as downloaded): every live
/// surfel's `updated` is at most its block's upper bound, its `created` at least its block's oldest.
inline void expectBlockBoundsHold(const SurfelMap& map, const std::vector<GpuSurfel>& slots) {
  const std::vector<std::uint32_t> upper = map.blockBoundsInUse();
  const std::vector<std::uint32_t> oldest = map.blockOldestInUse();
  ASSERT_EQ(upper.size(), (slots.size() + SUMA_WG_1D - 1) / SUMA_WG_1D);
  ASSERT_EQ(oldest.size(), upper.size());
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if (!(slots[i].flags & SUMA_SURFEL_ALIVE)) continue;
    ASSERT_LE(slots[i].updated, upper[i / SUMA_WG_1D]) << "slot " << i << ": the upper bound is not a bound";
    ASSERT_GE(slots[i].created, oldest[i / SUMA_WG_1D])
        << "slot " << i << ": the oldest bound is not a bound";
  }
}

struct MapFixture {
  explicit MapFixture(gpu::Context& ctx, const MapConfig& config = {})
      : pre(ctx, geometry),
        map(ctx, config),
        updater(ctx, geometry, config),
        view(ctx, modelGeometry(geometry, config.model_max_range_m), "test view"),
        cmd(ctx) {}

  /// Compaction (with offload / return) for the next scan, if due. `nothing_lost`: the live
  /// surfels, GPU + host, are the same multiset before and after.
  UpdateStats compact(bool* nothing_lost = nullptr) {
    std::vector<std::string> before;
    if (nothing_lost != nullptr) before = asSet(map.download());
    cmd.begin();
    updater.recordCompactionIfDue(cmd, map, next);
    cmd.end();
    cmd.submitAndWait();
    UpdateStats s = updater.finish(map);
    if (nothing_lost != nullptr) *nothing_lost = before == asSet(map.download());
    return s;
  }

  /// Step 5 for the next scan of `scene`, taken at T_world_sensor.
  UpdateStats update(const sim::AnalyticScene& scene, const Eigen::Isometry3d& T_world_sensor) {
    pre.run(scene.renderPixelCentres(geometry, T_world_sensor, 120.0));
    map.setPose(next, T_world_sensor);
    cmd.begin();
    updater.recordUpdate(cmd, map, next, pre.vertexMap(), pre.normalMap(), view);
    cmd.end();
    cmd.submitAndWait();
    ++next;
    return updater.finish(map);
  }

  UpdateStats integrate(const sim::AnalyticScene& scene, const Eigen::Isometry3d& T_world_sensor) {
    compact();
    return update(scene, T_world_sensor);
  }

  std::vector<Eigen::Isometry3d> poses() const {
    std::vector<Eigen::Isometry3d> out;
    for (std::uint32_t i = 0; i < map.numPoses(); ++i) out.push_back(map.pose(i));
    return out;
  }

  /// Every slot in use, live or not, in GPU order.
  std::vector<GpuSurfel> slots() const { return map.surfels().downloadVector<GpuSurfel>(map.size()); }

  SensorGeometry geometry;
  preprocess::Preprocessor pre;
  SurfelMap map;
  MapUpdater updater;
  ModelView view;
  gpu::CommandBuffer cmd;
  std::uint32_t next = 0;
};

}  // namespace suma::mapping::test_support
