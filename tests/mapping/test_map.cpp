// Paper steps 3 and 5 on the GPU: rendering against its CPU reference, and the map update's
// behaviour on scans of known geometry (confirmation, stability, creation, removal, compaction).
#include <cmath>
#include <cstdio>
#include <iostream>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "map_fixture.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/mapping/mapping_cpu.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::mapping {

namespace {

using test::GpuTest;

using test_support::at;
using test_support::MapFixture;

}  // namespace

TEST_F(GpuTest, RenderMatchesCpuReference) {
  MapFixture f(ctx());
  const auto scene = sim::AnalyticScene::courtyard();
  for (int i = 0; i < 4; ++i) f.integrate(scene, at(0.5 * i, 0.1 * i, 0.01 * i));
  const auto all = f.map.surfels().downloadVector<GpuSurfel>(f.map.size());
  for (bool points : {false, true}) {
    RenderRequest req;
    req.T_world_view = at(0.8, 0.2, 0.03);
    req.points_only = points;
    ModelRenderer renderer(ctx());
    ModelView view(ctx(), modelGeometry(f.geometry, 100.0), "render test");
    f.cmd.begin();
    renderer.record(f.cmd, f.map, req, view);
    f.cmd.barrier();
    f.cmd.end();
    f.cmd.submitAndWait();
    const RangeImage gpu = view.download();
    const RangeImage cpu =
        renderCpu(all, f.poses(), req, modelGeometry(f.geometry, 100.0), f.map.config().max_splat_px);
    const auto a = preprocess::compareImages(gpu, cpu);
    SCOPED_TRACE(std::string(points ? "points: " : "discs: ") + a.summary());
    // Same float arithmetic. Points: only a projection rounding at a pixel border may move a
    // surfel. Discs: scans of the same wall give overlapping, nearly coplanar discs whose depths at a
    // pixel tie within rounding, so the winner may differ (measured: 1.7 % of pixels) while the model
    // point, what tracking uses, stays the same: check the points of all pixels.
    EXPECT_GE(a.indexAgreement(), points ? 0.999 : 0.97);
    EXPECT_LT(a.max_vertex_error_m, 1e-3f);
    std::size_t close = 0, both = 0;
    for (std::size_t i = 0; i < gpu.vertices.size(); ++i) {
      if (gpu.vertices[i].w() <= 0.0f || cpu.vertices[i].w() <= 0.0f) continue;
      ++both;
      close += (gpu.vertices[i].head<3>() - cpu.vertices[i].head<3>()).norm() < 0.01f;
    }
    // A surfel centre on a pixel border may also land in a pixel that the other side leaves empty
    // (std::atan2 / asin against NIR's polynomials): as rare as a different winner.
    EXPECT_GE(static_cast<double>(both), 0.999 * static_cast<double>(a.valid_a));
    EXPECT_GE(static_cast<double>(close), 0.998 * static_cast<double>(both));
    EXPECT_GT(gpu.validVertices(), gpu.vertices.size() * 8 / 10);
  }
}

// The loop closer's old view (decision 96): an inactive render restricted to the surfels alive
// within a window of scans. With an active window of 2 scans, a drive through the courtyard leaves
// a layer of surfels per few scans, each inactive soon after. The windowed render matches renderCpu
// with the same request, draws only surfels of the window, skips the blocks that hold none (by the
// block bounds, which must hold), and draws less than the whole inactive map.
TEST_F(GpuTest, WindowedInactiveRenderMatchesCpuAndSkipsBlocks) {
  MapConfig config;
  config.active_window_scans = 2;
  config.compact_every = 3;
  MapFixture f(ctx(), config);
  const auto scene = sim::AnalyticScene::courtyard();
  for (int i = 0; i < 14; ++i) f.integrate(scene, at(-6.0 + 1.0 * i, 0.3 * std::sin(i), 0.05 * i));
  const auto all = f.map.surfels().downloadVector<GpuSurfel>(f.map.size());
  test_support::expectBlockBoundsHold(f.map, all);
  const std::uint32_t blocks_in_use = (f.map.size() + SUMA_WG_1D - 1) / SUMA_WG_1D;
  RenderRequest req;
  req.T_world_view = at(-3.5, 0.2, 0.1);
  req.mode = RenderMode::Inactive;
  req.active_since = f.updater.activeSince(f.next);
  const ModelRenderer renderer(ctx());
  ModelView view(ctx(), modelGeometry(f.geometry, 100.0), "window test");
  const auto render = [&](const RenderRequest& r) {
    f.cmd.begin();
    renderer.record(f.cmd, f.map, r, view);
    f.cmd.barrier();
    f.cmd.end();
    f.cmd.submitAndWait();
    return view.download();
  };
  const RangeImage whole = render(req);
  const std::uint32_t blocks_whole = view.blockList().size();
  req.window_lo = 2;
  req.window_hi = 4;
  const RangeImage windowed = render(req);
  const std::uint32_t blocks_windowed = view.blockList().size();
  const RangeImage cpu =
      renderCpu(all, f.poses(), req, modelGeometry(f.geometry, 100.0), f.map.config().max_splat_px);
  const auto a = preprocess::compareImages(windowed, cpu);
  SCOPED_TRACE(a.summary());
  EXPECT_GE(a.indexAgreement(), 0.97);
  EXPECT_LT(a.max_vertex_error_m, 1e-3f);
  std::size_t drawn = 0;
  for (std::size_t pix = 0; pix < windowed.indices.size(); ++pix) {
    const std::uint32_t i = windowed.indices[pix];
    if (i == SUMA_INVALID_INDEX) continue;
    ++drawn;
    ASSERT_LT(i, all.size());
    ASSERT_TRUE(all[i].updated >= req.window_lo && all[i].created <= req.window_hi &&
                all[i].updated < req.active_since)
        << "pixel " << pix << " drew surfel " << i << " (created " << all[i].created << ", updated "
        << all[i].updated << ")";
  }
  EXPECT_GT(drawn, windowed.indices.size() / 20) << "the window's layer is drawn";
  EXPECT_LT(windowed.validVertices(), whole.validVertices())
      << "the window draws less than the whole old map";
  EXPECT_LT(blocks_windowed, blocks_whole) << "blocks outside the window are not dispatched";
  EXPECT_LT(blocks_whole, blocks_in_use)
      << "the recent (active) blocks are not dispatched by an inactive view";
  std::printf("blocks in use %u, inactive view %u, windowed %u; pixels drawn %zu of %zu\n", blocks_in_use,
              blocks_whole, blocks_windowed, drawn, windowed.indices.size());
}

TEST_F(GpuTest, StaticSceneIsConfirmedNotDuplicated) {
  MapFixture f(ctx());
  const auto scene = sim::AnalyticScene::courtyard();
  const UpdateStats first = f.integrate(scene, at(0, 0));
  EXPECT_EQ(first.surfels_before, 0u);
  EXPECT_GT(first.created,
            f.geometry.width * f.geometry.height * 8u / 10u);  // nearly every pixel has a normal
  // The same view again: measurements match their surfels; almost nothing new.
  const UpdateStats second = f.integrate(scene, at(0, 0));
  EXPECT_LT(second.created, first.created / 50) << "created " << second.created;
  f.integrate(scene, at(0, 0));
  const auto surfels = f.map.download();
  std::size_t stable = 0;
  for (const GpuSurfel& s : surfels) stable += s.normal.w >= f.map.config().stability_stable;
  EXPECT_GT(stable, surfels.size() * 9 / 10) << "confirmed three times: stable";
  for (const GpuSurfel& s : surfels) {
    // The radii are floats: the bounds as the GPU sees them (float(0.3) > 0.3).
    ASSERT_GE(s.position.w, static_cast<float>(f.map.config().min_radius_m));
    ASSERT_LE(s.position.w, static_cast<float>(f.map.config().max_radius_m));
    ASSERT_NEAR(Eigen::Vector3f(s.normal.x, s.normal.y, s.normal.z).norm(), 1.0f, 1e-4f);
  }
}

// The viewers' map stream (decision 106): after each scan, createdSince(first scan not sent yet)
// returns the map-frame centres of exactly the live surfels created since, compactions between
// calls included, and none of those from before; the new ones are the slots at the end, so a tail
// of the scan's creation count holds them all.
TEST_F(GpuTest, CreatedSinceGivesEachNewSurfelOnce) {
  MapConfig config;
  config.compact_every = 3;
  MapFixture f(ctx(), config);
  const auto scene = sim::AnalyticScene::courtyard();
  std::uint32_t from = 0;
  std::size_t compactions = 0;
  for (int k = 0; k < 8; ++k) {
    const UpdateStats c = f.compact();
    compactions += c.compacted;
    const UpdateStats u = f.update(scene, at(1.5 * k, 0.2 * k, 0.05 * k));
    // The scan's new surfels are the last u.created slots: a tail of exactly that finds them all.
    const std::vector<Eigen::Vector3f> got = f.map.createdSince(from, u.created);
    // The expected: every live surfel created at `from` or later, moved by its pose.
    std::vector<Eigen::Vector3f> want;
    for (const GpuSurfel& s : f.map.downloadGpu()) {
      if (s.created < from) continue;
      want.push_back(
          (f.map.pose(s.pose_id) * Eigen::Vector3d(s.position.x, s.position.y, s.position.z)).cast<float>());
    }
    ASSERT_EQ(got.size(), want.size()) << "scan " << k;
    ASSERT_GT(got.size(), 0u) << "scan " << k << ": a moving sensor adds surfels";
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_LT((got[i] - want[i]).norm(), 1e-5f) << k << " " << i;
    from = f.map.numPoses();
    EXPECT_TRUE(f.map.createdSince(from, 1u << 20).empty()) << "nothing created since scan " << k;
  }
  EXPECT_GE(compactions, 2u);
  // A short tail sees only the newest slots.
  EXPECT_LE(f.map.createdSince(0, 100).size(), 100u);
}

TEST_F(GpuTest, MovingObjectIsRemovedStaticOnesStay) {
  MapConfig config;
  config.compact_every = 2;
  MapFixture f(ctx(), config);
  // A box that moves 2.5 m along y every scan, never returning: its surfels are never confirmed.
  for (int i = 0; i < 8; ++i) {
    auto scene = sim::AnalyticScene::courtyard();
    scene.add(sim::Box{Eigen::Vector3d(-8, -10 + 2.5 * i, 0), Eigen::Vector3d(-6, -8 + 2.5 * i, 2)});
    f.integrate(scene, at(0, 0));
  }
  std::size_t old_on_box = 0, recent_on_box = 0, static_old = 0, total = 0;
  for (const GpuSurfel& s : f.map.download()) {
    const Eigen::Vector3d p =
        f.map.pose(s.pose_id) * Eigen::Vector3d(s.position.x, s.position.y, s.position.z);
    const bool on_box =
        p.x() > -8.05 && p.x() < -5.95 && std::abs(p.y()) < 11.5 && p.z() > 0.05 && p.z() < 2.05;
    // Unconfirmed surfels older than unstable_max_age (3) scans are removed: the box's copies
    // from scans 0..3 must be gone; those of scans 6 and 7 may still be there.
    if (on_box && s.created <= 3) ++old_on_box;
    if (on_box && s.created >= 6) ++recent_on_box;
    if (!on_box && s.created == 0) ++static_old;
    ++total;
  }
  EXPECT_EQ(old_on_box, 0u) << "of " << total;
  EXPECT_GT(recent_on_box, 100u);
  EXPECT_GT(static_old, 30000u) << "the static courtyard from the first scan stays";
  EXPECT_GE(f.map.size(), total);
}

TEST_F(GpuTest, CapacityLimitEvictsTheOldestSurfels) {
  MapConfig config;
  config.capacity = 150000;  // about 2.6 scans of new surfels
  config.compact_every = 1;
  MapFixture f(ctx(), config);
  const auto scene = sim::AnalyticScene::courtyard();
  std::uint32_t evict_before = 0;
  for (int i = 0; i < 12; ++i) {  // a new view each scan: every scan brings new surfels
    const int row = i / 6, column = i % 6;
    const UpdateStats s = f.integrate(scene, at(1.5 * column - 4.0, 2.0 * row, 0.3 * i));
    ASSERT_LE(f.map.size(), config.capacity);
    evict_before = std::max(evict_before, s.evict_before);
  }
  EXPECT_GT(evict_before, 0u) << "capacity pressure must evict";
  const auto live = f.map.download();
  ASSERT_GT(live.size(), 40000u) << "the map keeps working";
  std::uint32_t newest = 0;
  for (const GpuSurfel& s : live) {
    EXPECT_GE(s.updated, evict_before) << "an evicted-age surfel survived";
    newest = std::max(newest, s.updated);
  }
  EXPECT_EQ(newest, 11u);
}

}  // namespace suma::mapping
