// Paper step 5 on the GPU against its CPU reference (mapping_cpu.hpp) on real KITTI scans: every
// update pass on its own (associate, update, maintain, create), whole MapUpdater updates, compaction,
// and the map at capacity. Tolerances and measured figures: modules/mapping/README.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "map_fixture.hpp"
#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/mapping/map_updater.hpp"
#include "suma/mapping/mapping_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "test_data.hpp"

namespace suma::mapping {

/// This test drives the update passes one at a time, in MapUpdater's place: it moves the map's
/// count after the create pass as MapUpdater::finish does.
struct SurfelMapTestAccess {
  static void setSize(SurfelMap& map, std::uint32_t count) { map.setSize(count); }
};

namespace {

using test::GpuTest;
constexpr const char* kDrive = "2011_09_26_drive_0048_sync";

// Tolerances of GPU vs CPU surfels where the driver's arithmetic is not reproduced exactly (see
// bitExactDriver): positions and radii come from +, *, /, sqrt, which a driver may only contract
// (a * b + c fused); stabilities go through exp / log, whose last bits are each driver's own. Times,
// pose ids and flags are always exact.
struct Tolerance {
  float position_rel = 1e-5f;  ///< |dp| / max(1 m, |p|)
  float normal = 1e-5f;        ///< |dn| (unit vectors)
  float radius_rel = 1e-6f;
  float stability = 1e-5f;  ///< log-odds, absolute
};

struct SurfelDiff {
  std::size_t compared = 0;
  std::size_t bit_identical = 0;
  std::size_t mismatched = 0;  ///< outside the tolerance in any field, or a discrete field differs
  std::size_t discrete = 0;    ///< flags, pose id, created or updated differ
  std::size_t normal_bits = 0, stability_bits = 0;  ///< not bit-identical in the normal / stability
  float max_position_rel = 0.0f, max_normal = 0.0f, max_radius_rel = 0.0f, max_stability = 0.0f;
  std::vector<std::size_t> first_bad;  ///< first slots that are not bit-identical

  std::string summary() const {
    char buf[320];
    std::snprintf(
        buf, sizeof(buf),
        "%zu surfels: %zu bit-identical, %zu mismatched (%zu discrete); last bits differ: normal %zu, "
        "stability %zu; max |dp|rel %.2g, |dn| %.2g, |dr|rel %.2g, |dw| %.2g",
        compared, bit_identical, mismatched, discrete, normal_bits, stability_bits, max_position_rel,
        max_normal, max_radius_rel, max_stability);
    return buf;
  }
  void add(const SurfelDiff& o) {
    compared += o.compared;
    bit_identical += o.bit_identical;
    mismatched += o.mismatched;
    discrete += o.discrete;
    normal_bits += o.normal_bits;
    stability_bits += o.stability_bits;
    max_position_rel = std::max(max_position_rel, o.max_position_rel);
    max_normal = std::max(max_normal, o.max_normal);
    max_radius_rel = std::max(max_radius_rel, o.max_radius_rel);
    max_stability = std::max(max_stability, o.max_stability);
  }
};

Eigen::Vector3f p3(const shaders::glsl::vec4& v) { return {v.x, v.y, v.z}; }

std::string describe(const GpuSurfel& s) {
  std::ostringstream o;
  o.precision(9);
  o << "p (" << s.position.x << ", " << s.position.y << ", " << s.position.z << ") r " << s.position.w
    << " n (" << s.normal.x << ", " << s.normal.y << ", " << s.normal.z << ") w " << s.normal.w << " pose "
    << s.pose_id << " created " << s.created << " updated " << s.updated << " flags " << s.flags;
  return o.str();
}

SurfelDiff compareSurfels(const std::vector<GpuSurfel>& gpu, const std::vector<GpuSurfel>& cpu,
                          const Tolerance& tol = {}) {
  SurfelDiff d;
  d.compared = std::min(gpu.size(), cpu.size());
  for (std::size_t i = 0; i < d.compared; ++i) {
    const GpuSurfel& a = gpu[i];
    const GpuSurfel& b = cpu[i];
    if (std::memcmp(&a, &b, sizeof(GpuSurfel)) == 0) {
      ++d.bit_identical;
      continue;
    }
    const bool discrete =
        a.flags != b.flags || a.pose_id != b.pose_id || a.created != b.created || a.updated != b.updated;
    const float dp = (p3(a.position) - p3(b.position)).norm() / std::max(1.0f, p3(b.position).norm());
    const float dn = (p3(a.normal) - p3(b.normal)).norm();
    const float dr = std::abs(a.position.w - b.position.w) / std::max(1e-6f, std::abs(b.position.w));
    const float dw = std::abs(a.normal.w - b.normal.w);
    d.max_position_rel = std::max(d.max_position_rel, dp);
    d.max_normal = std::max(d.max_normal, dn);
    d.max_radius_rel = std::max(d.max_radius_rel, dr);
    d.max_stability = std::max(d.max_stability, dw);
    d.discrete += discrete;
    d.normal_bits += std::memcmp(&a.normal, &b.normal, 12) != 0;
    d.stability_bits += std::memcmp(&a.normal.w, &b.normal.w, 4) != 0;
    // Written so that NaN counts as a mismatch.
    const bool within =
        dp <= tol.position_rel && dn <= tol.normal && dr <= tol.radius_rel && dw <= tol.stability;
    if (discrete || !within) ++d.mismatched;
    if (d.first_bad.size() < 5) d.first_bad.push_back(i);
  }
  return d;
}

// Where the CPU reference reproduces the driver's arithmetic exactly: lavapipe of Mesa 22.3 on a CPU
// with FMA (mapping_cpu.cpp spells out its lowering, exp2 and log2). There every surfel, bid and
// count must be bit-identical. Other drivers round exp / log (and, contracting a * b + c, products)
// their own way: values within Tolerance, and a rare decision at a threshold (d < max_distance,
// stability < stability_remove, ...) may flip; those are bounded by 0.1 % (not measured here: the
// tests run on lavapipe).
bool bitExactDriver(const gpu::Context& ctx) {
  const gpu::DeviceInfo& info = ctx.info();
  return info.driver_name == "llvmpipe" && info.driver_info.rfind("Mesa 22.3", 0) == 0 &&
         __builtin_cpu_supports("fma");
}

std::size_t allowedFlips(bool exact, std::size_t n) { return exact ? 0 : n / 1000; }

void expectCountMatches(std::size_t gpu, std::size_t cpu, bool exact, const char* what) {
  const std::size_t diff = gpu > cpu ? gpu - cpu : cpu - gpu;
  EXPECT_LE(diff, allowedFlips(exact, std::max(gpu, cpu))) << what << ": gpu " << gpu << ", cpu " << cpu;
}

// Fails with the first differing surfels spelled out.
void expectSurfelsMatch(const std::vector<GpuSurfel>& gpu, const std::vector<GpuSurfel>& cpu,
                        const SurfelDiff& d, bool exact, const std::string& what) {
  EXPECT_EQ(gpu.size(), cpu.size()) << what;
  const bool too_many = d.mismatched > allowedFlips(exact, d.compared);
  EXPECT_FALSE(too_many) << what << ": " << d.summary();
  if (exact) {
    EXPECT_EQ(d.bit_identical, d.compared)
        << what << " (lavapipe: the reference reproduces its arithmetic bit for bit): " << d.summary();
  }
  if (too_many || (exact && d.bit_identical != d.compared)) {
    for (std::size_t i : d.first_bad) {
      ADD_FAILURE() << what << " slot " << i << "\n  gpu " << describe(gpu[i]) << "\n  cpu "
                    << describe(cpu[i]);
    }
  }
}

std::size_t countDifferent(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::size_t n = a.size() == b.size() ? 0 : std::max(a.size(), b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) n += a[i] != b[i];
  return n;
}

// Real scans of drive 0048 with their ground-truth poses (relative to the first scan), preprocessed
// on the GPU, and a map that the test updates.
struct KittiMap {
  KittiMap(gpu::Context& c, const std::string& drive, const MapConfig& cfg)
      : ctx(c),
        config(cfg),
        src(io::openSource(drive)),
        pre(c, geometry),
        map(c, cfg),
        updater(c, geometry, cfg),
        view(c, modelGeometry(geometry, cfg.model_max_range_m), "update view"),
        cmd(c),
        exact(bitExactDriver(c)) {
    const auto gts = src->groundTruth();
    if (gts.empty() || gts[0].poses.size() != src->size())
      throw std::runtime_error("drive 0048 has no ground truth");
    truth = gts[0].poses;
  }

  Eigen::Isometry3d pose(std::uint32_t scan) const {
    return truth[0].T_world_sensor.inverse() * truth[scan].T_world_sensor;
  }
  std::vector<Eigen::Isometry3d> poses() const {
    std::vector<Eigen::Isometry3d> out;
    for (std::uint32_t i = 0; i < map.numPoses(); ++i) out.push_back(map.pose(i));
    return out;
  }
  std::vector<GpuSurfel> slots() const { return map.surfels().downloadVector<GpuSurfel>(map.size()); }
  RangeImage preprocess(std::uint32_t scan) {
    pre.run(src->read(scan));
    return pre.download();
  }
  UpdateParams params(std::uint32_t scan, std::uint32_t evict_before = 0) const {
    UpdateParams p{};
    p.image = gpu::toGpu(geometry);
    p.scan = scan;
    p.num_surfels = map.size();
    p.capacity = map.capacity();
    p.unstable_max_age = config.unstable_max_age;
    p.evict_before = evict_before;
    p.skip_below = updater.maintainSkipBelow(scan);  // maintain skips blocks as MapUpdater's does
    return p;
  }
  template <typename F>
  void submit(F&& record) {
    cmd.begin();
    record(cmd);
    cmd.barrier();
    cmd.end();
    cmd.submitAndWait();
  }

  gpu::Context& ctx;
  MapConfig config;
  SensorGeometry geometry;
  std::unique_ptr<io::ScanSource> src;
  Trajectory truth;
  preprocess::Preprocessor pre;
  SurfelMap map;
  MapUpdater updater;
  ModelView view;
  gpu::CommandBuffer cmd;
  bool exact;
};

// One MapUpdater step (compaction when due, then the update) compared with compactCpu and updateCpu
// on the GPU's state before it. Returns the GPU's stats.
struct StepResult {
  UpdateStats gpu;
  CpuUpdateStats cpu;
  SurfelDiff diff;
  std::vector<GpuSurfel> before, gpu_after, cpu_after;
  bool compacted = false;
  std::size_t reclaimed = 0;  ///< slots the compaction before the update freed
  // With own_index_map: updateCpu rendering its index map with renderCpu.
  std::size_t index_pixels_differ = 0;  ///< renderCpu's index map vs the GPU's
  CpuUpdateStats own;
  SurfelDiff own_old_slots;  ///< surfels that existed before the update (created ones may shift)
};

StepResult updaterStep(KittiMap& m, std::uint32_t scan, bool own_index_map = false) {
  StepResult r;
  const RangeImage data = m.preprocess(scan);
  // Compaction (when due), against compactCpu: identical arrays, order kept.
  const std::vector<GpuSurfel> uncompacted = m.slots();
  m.submit([&](gpu::CommandBuffer& cmd) { m.updater.recordCompactionIfDue(cmd, m.map, scan); });
  r.compacted = m.updater.finish(m.map).compacted;
  if (r.compacted) {
    const std::vector<GpuSurfel> gpu = m.slots(), cpu = compactCpu(uncompacted);
    r.reclaimed = uncompacted.size() - cpu.size();
    EXPECT_EQ(gpu.size(), cpu.size()) << "scan " << scan;
    EXPECT_TRUE(gpu.size() == cpu.size() &&
                (gpu.empty() || std::memcmp(gpu.data(), cpu.data(), gpu.size() * sizeof(GpuSurfel)) == 0))
        << "compaction differs at scan " << scan;
  }
  m.map.setPose(scan, m.pose(scan));
  r.before = m.slots();
  m.submit([&](gpu::CommandBuffer& cmd) {
    m.updater.recordUpdate(cmd, m.map, scan, m.pre.vertexMap(), m.pre.normalMap(), m.view);
  });
  r.gpu = m.updater.finish(m.map);
  r.gpu_after = m.slots();
  const std::vector<std::uint32_t> index_map = m.view.download().indices;

  UpdateParams p = m.params(scan, r.gpu.evict_before);
  p.num_surfels = r.gpu.surfels_before;
  r.cpu_after = r.before;
  const std::vector<Eigen::Isometry3d> poses = m.poses();
  r.cpu = updateCpu(r.cpu_after, viewPosesCpu(poses, poses.at(scan)), data, index_map, p,
                    mapConstantsCpu(m.config, m.geometry));
  r.diff = compareSurfels(r.gpu_after, r.cpu_after);
  if (own_index_map) {
    RenderRequest req;  // as MapUpdater::recordUpdate, and as updateCpu's second overload
    req.T_world_view = poses.at(scan);
    req.active_since = m.updater.activeSince(scan);
    req.points_only = true;
    const RangeImage cpu_index = renderCpu(
        r.before, poses, req, modelGeometry(m.geometry, m.config.model_max_range_m), m.config.max_splat_px);
    r.index_pixels_differ = countDifferent(index_map, cpu_index.indices);
    std::vector<GpuSurfel> own = r.before;
    r.own = updateCpu(own, poses, data, p, m.config, m.geometry);
    const auto old_slots = [&](const std::vector<GpuSurfel>& v) {
      return std::vector<GpuSurfel>(v.begin(), v.begin() + std::min<std::size_t>(v.size(), p.num_surfels));
    };
    r.own_old_slots = compareSurfels(old_slots(r.gpu_after), old_slots(own));
  }
  return r;
}

// Surfels that capacity pressure evicted in an update: alive before, not updated, removed, and last
// updated before evict_before.
std::size_t countEvicted(const std::vector<GpuSurfel>& before, const std::vector<GpuSurfel>& after,
                         std::uint32_t evict_before) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < before.size() && i < after.size(); ++i) {
    n += (before[i].flags & SUMA_SURFEL_ALIVE) && !(after[i].flags & SUMA_SURFEL_ALIVE) &&
         before[i].updated < evict_before;
  }
  return n;
}

std::size_t countRemoved(const std::vector<GpuSurfel>& before, const std::vector<GpuSurfel>& after) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < before.size() && i < after.size(); ++i) {
    n += (before[i].flags & SUMA_SURFEL_ALIVE) && !(after[i].flags & SUMA_SURFEL_ALIVE);
  }
  return n;
}

}  // namespace

// Each pass on its own: the GPU pass and its CPU twin start from the same (GPU) state, so a
// difference points at one shader. 5 consecutive scans of drive 0048 at their true poses.
TEST_F(GpuTest, KittiUpdatePassesMatchCpuPassByPass) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, kDrive);
  KittiMap m(ctx(), drive, MapConfig{});
  const std::uint32_t pixels = static_cast<std::uint32_t>(m.geometry.width * m.geometry.height);
  const MapConstants k = mapConstantsCpu(m.config, m.geometry);
  UpdateBuffers work(ctx(), pixels, m.config.capacity);
  work.constants.upload(&k, sizeof(k));
  const ModelRenderer renderer(ctx());
  const AssociatePass associate(ctx());
  const SurfelUpdatePass update(ctx());
  MaintainPass maintain(ctx());
  const SurfelCreatePass create(ctx());

  SurfelDiff total;
  std::size_t assoc_pixels = 0, bids = 0, updated = 0, penalized = 0, created = 0;
  for (std::uint32_t scan = 0; scan < 5; ++scan) {
    SCOPED_TRACE("scan " + std::to_string(scan));
    const RangeImage data = m.preprocess(scan);
    m.map.setPose(scan, m.pose(scan));
    RenderRequest req;  // the update's index map, as MapUpdater::recordUpdate renders it
    req.T_world_view = m.map.pose(scan);
    req.mode = RenderMode::Active;
    req.active_since = m.updater.activeSince(scan);
    req.points_only = true;
    m.submit([&](gpu::CommandBuffer& cmd) { renderer.record(cmd, m.map, req, m.view); });
    const std::vector<std::uint32_t> index_map = m.view.download().indices;
    const UpdateParams p = m.params(scan);
    const std::vector<Eigen::Isometry3d> poses = m.poses();
    const std::vector<shaders::glsl::mat4> view_poses = viewPosesCpu(poses, poses.at(scan));

    // associate
    const std::vector<GpuSurfel> s0 = m.slots();
    m.submit([&](gpu::CommandBuffer& cmd) {
      associate.record(cmd, p, m.pre.vertexMap(), m.pre.normalMap(), m.view.indices, m.view.vertices,
                       m.view.normals, m.map.surfels(), work);
    });
    const std::vector<GpuSurfel> s1 = m.slots();
    const auto gpu_assoc = work.assoc.downloadVector<std::uint32_t>(pixels);
    const auto gpu_claims = work.claims.downloadVector<std::uint64_t>(p.num_surfels);
    std::vector<GpuSurfel> cpu = s0;
    UpdateWork cw;
    associateCpu(cpu, view_poses, data, index_map, p, k, cw);
    EXPECT_LE(countDifferent(gpu_assoc, cw.assoc), allowedFlips(m.exact, pixels))
        << "associate: pixels with another decision";
    std::size_t bids_differ = gpu_claims.size() == cw.claims.size() ? 0 : gpu_claims.size();
    for (std::size_t i = 0; i < std::min(gpu_claims.size(), cw.claims.size()); ++i) {
      bids_differ += gpu_claims[i] != cw.claims[i];
    }
    EXPECT_LE(bids_differ, allowedFlips(m.exact, gpu_claims.size())) << "associate: winning bids";
    SurfelDiff d = compareSurfels(s1, cpu);
    expectSurfelsMatch(s1, cpu, d, m.exact, "associate (penalty flags)");
    total.add(d);
    for (std::uint32_t a : gpu_assoc) assoc_pixels += a < SUMA_ASSOC_CREATE;
    for (std::uint64_t c : gpu_claims) bids += c != ~0ull;

    // update (from the GPU's associate results)
    m.submit([&](gpu::CommandBuffer& cmd) {
      update.record(cmd, p, m.pre.vertexMap(), m.pre.normalMap(), m.map.surfels(), m.view.viewPoses(),
                    m.map.blockBounds(), work);
    });
    const std::vector<GpuSurfel> s2 = m.slots();
    cpu = s1;
    cw.assoc = gpu_assoc;
    cw.claims = gpu_claims;
    updated += updateSurfelsCpu(cpu, view_poses, data, p, k, cw);
    d = compareSurfels(s2, cpu);
    expectSurfelsMatch(s2, cpu, d, m.exact, "update");
    total.add(d);

    // maintain
    m.submit([&](gpu::CommandBuffer& cmd) {
      maintain.record(cmd, p, m.map.surfels(), m.map.blockBoundsInUse(), work);
    });
    const std::vector<GpuSurfel> s3 = m.slots();
    cpu = s2;
    penalized += maintainCpu(cpu, p, k).penalized;
    d = compareSurfels(s3, cpu);
    expectSurfelsMatch(s3, cpu, d, m.exact, "maintain");
    total.add(d);

    // create
    m.submit([&](gpu::CommandBuffer& cmd) {
      create.record(cmd, p, m.pre.vertexMap(), m.pre.normalMap(), m.map.surfels(), m.map.blockBounds(),
                    m.map.blockOldest(), work);
    });
    const std::uint32_t wanted = SurfelCreatePass::newCount(work, pixels);
    SurfelMapTestAccess::setSize(m.map, std::min(wanted, m.map.capacity()));
    const std::vector<GpuSurfel> s4 = m.slots();
    cpu = s3;
    createCpu(cpu, data, p, k, cw);
    expectCountMatches(wanted, cw.wanted, m.exact, "create: new count");
    d = compareSurfels(s4, cpu);
    expectSurfelsMatch(s4, cpu, d, m.exact, "create");
    total.add(d);
    created += wanted - p.num_surfels;
  }
  std::printf(
      "5 scans, all passes: %s\n  associated pixels %zu, winning bids %zu, updated %zu, penalized %zu, "
      "created %zu\n",
      total.summary().c_str(), assoc_pixels, bids, updated, penalized, created);
  // The scans must exercise every branch.
  EXPECT_GT(bids, 20000u);
  EXPECT_GT(penalized, 100u);
  EXPECT_GT(created, 50000u);
  ::testing::Test::RecordProperty("surfels_compared", std::to_string(total.compared));
  ::testing::Test::RecordProperty("bit_identical", std::to_string(total.bit_identical));
}

// Whole updates through MapUpdater (render, associate, update, maintain, create in one submission)
// against updateCpu from the GPU's state before each update, with the GPU's index map; compaction
// every 3 scans against compactCpu. Then end to end: updateCpu rendering its own index map with
// renderCpu, whose projection (std::atan2 / asin) puts a surfel centre lying on a pixel border into
// the neighbouring pixel now and then (measured: 4..15 of 57,600 pixels a scan). Each such pixel
// changes at most two existing surfels (the one the GPU associated, the one the CPU did) and one
// creation; the bounds say exactly that.
TEST_F(GpuTest, KittiMapUpdaterMatchesUpdateCpu) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, kDrive);
  MapConfig config;
  config.compact_every = 3;
  KittiMap m(ctx(), drive, config);
  const std::size_t pixels = static_cast<std::size_t>(m.geometry.width) * m.geometry.height;
  SurfelDiff total, own_total;
  int compactions = 0;
  std::size_t reclaimed = 0, index_pixels_differ = 0;
  for (std::uint32_t scan = 0; scan < 8; ++scan) {
    SCOPED_TRACE("scan " + std::to_string(scan));
    const StepResult r = updaterStep(m, scan, /*own_index_map=*/true);
    compactions += r.compacted;
    reclaimed += r.reclaimed;
    expectCountMatches(r.gpu.surfels_after, r.cpu.surfels_after, m.exact, "slots in use");
    expectCountMatches(r.gpu.created, r.cpu.created, m.exact, "created");
    EXPECT_EQ(r.cpu.dropped_at_capacity, 0u);
    EXPECT_EQ(r.gpu.dropped_at_capacity, 0u);
    expectCountMatches(countRemoved(r.before, r.gpu_after), r.cpu.maintain.removed(), m.exact, "removed");
    expectSurfelsMatch(r.gpu_after, r.cpu_after, r.diff, m.exact, "MapUpdater vs updateCpu");
    total.add(r.diff);
    // End to end, with renderCpu's index map.
    EXPECT_LE(r.index_pixels_differ, pixels / 1000);
    EXPECT_LE(r.own_old_slots.mismatched,
              2 * r.index_pixels_differ + allowedFlips(m.exact, r.own_old_slots.compared));
    EXPECT_LE(std::abs(static_cast<long>(r.own.created) - static_cast<long>(r.gpu.created)),
              static_cast<long>(r.index_pixels_differ + allowedFlips(m.exact, r.gpu.created)));
    index_pixels_differ += r.index_pixels_differ;
    own_total.add(r.own_old_slots);
    std::printf(
        "scan %u: created %u, updated %u, removed %u; %s\n  own index map: %zu pixels differ, created %u; "
        "existing slots: %s\n",
        scan, r.cpu.created, r.cpu.updated, r.cpu.maintain.removed(), r.diff.summary().c_str(),
        r.index_pixels_differ, r.own.created, r.own_old_slots.summary().c_str());
  }
  EXPECT_EQ(compactions, 2);  // scans 3 and 6
  EXPECT_GT(reclaimed, 10000u) << "compaction must have had removed surfels to reclaim";
  std::printf("8 scans: %s\n  own index map: %zu pixels differ in all; existing slots: %s\n",
              total.summary().c_str(), index_pixels_differ, own_total.summary().c_str());
  ::testing::Test::RecordProperty("surfels_compared", std::to_string(total.compared));
  ::testing::Test::RecordProperty("bit_identical", std::to_string(total.bit_identical));
  ::testing::Test::RecordProperty("own_index_map_pixels_differ", std::to_string(index_pixels_differ));
}

// Block bounds (docs/decisions.md 33): with an active window of 2 scans most of the map is inactive,
// so the active renders and maintain skip whole blocks. The map must come out exactly as the CPU
// reference (which skips nothing) decides, every live surfel's `updated` must stay within its
// block's bound, and blocks must really have been skipped. The window is shorter than the
// unstable-age rule here, which maintain must still apply (MapUpdater::maintainSkipBelow).
TEST_F(GpuTest, KittiBlockSkippingChangesNothing) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, kDrive);
  MapConfig config;
  config.compact_every = 3;
  config.active_window_scans = 2;
  KittiMap m(ctx(), drive, config);
  std::size_t skippable = 0, blocks_in_use = 0;
  for (std::uint32_t scan = 0; scan < 8; ++scan) {
    SCOPED_TRACE("scan " + std::to_string(scan));
    const StepResult r = updaterStep(m, scan, /*own_index_map=*/true);
    expectCountMatches(r.gpu.created, r.cpu.created, m.exact, "created");
    expectSurfelsMatch(r.gpu_after, r.cpu_after, r.diff, m.exact, "MapUpdater vs updateCpu");
    EXPECT_LE(r.index_pixels_differ, m.geometry.width * m.geometry.height / 1000u)
        << "the GPU index map (with skipped blocks) against renderCpu (without)";
    const auto bounds = m.map.blockBounds().downloadVector<std::uint32_t>(m.map.numBlocks());
    const std::vector<GpuSurfel> slots = m.slots();
    test_support::expectBlockBoundsHold(m.map, slots);
    const std::uint32_t next_active = m.updater.activeSince(scan + 1);
    for (std::size_t b = 0; b * SUMA_WG_1D < slots.size(); ++b) {
      ++blocks_in_use;
      skippable += bounds[b] < next_active;
    }
  }
  std::printf("blocks in use over 8 scans: %zu, of them skippable at the next scan: %zu\n", blocks_in_use,
              skippable);
  EXPECT_GT(skippable, 0u) << "an active window of 2 scans must leave blocks inactive";
}

// CompactPass on its own against compactCpu, on a real map with holes in many patterns (every
// live/dead run length, partial last workgroup, tiny counts).
TEST_F(GpuTest, CompactPassMatchesCpu) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, kDrive);
  MapConfig config;
  config.compact_every = 0;
  KittiMap m(ctx(), drive, config);
  for (std::uint32_t scan = 0; scan < 5; ++scan) updaterStep(m, scan);
  std::vector<GpuSurfel> slots = m.slots();
  ASSERT_GT(std::count_if(slots.begin(), slots.end(),
                          [](const GpuSurfel& s) { return !(s.flags & SUMA_SURFEL_ALIVE); }),
            1000)
      << "maintain removed surfels";
  // More holes: runs of dead slots of every length 1..600 (across workgroup borders).
  std::uint32_t state = 12345u;
  for (std::size_t i = 0; i < slots.size();) {
    state = state * 1664525u + 1013904223u;
    const std::size_t run = 1 + (state >> 8) % 600;
    if ((state >> 4) & 1u) {
      for (std::size_t j = i; j < std::min(slots.size(), i + run); ++j) slots[j].flags = 0u;
    }
    i += run;
  }
  m.map.surfels().uploadVector(slots);
  const CompactPass compact(ctx());
  UpdateBuffers work(ctx(), static_cast<std::size_t>(m.geometry.width * m.geometry.height), config.capacity);
  const auto all = static_cast<std::uint32_t>(slots.size());
  for (std::uint32_t count : {all, std::min(all, 100000u), 256u * 37u, 255u, 1u, 0u}) {
    SCOPED_TRACE("count " + std::to_string(count));
    const std::vector<GpuSurfel> src(slots.begin(), slots.begin() + count);
    m.submit([&](gpu::CommandBuffer& cmd) {
      compact.record(cmd, m.map.surfels(), count, m.map.spareSurfels(), m.map.blockBounds(),
                     m.map.blockOldest(), work);
    });
    const std::uint32_t n = CompactPass::compactedCount(work, count);
    const std::vector<GpuSurfel> cpu = compactCpu(src);
    ASSERT_EQ(n, cpu.size());
    const std::vector<GpuSurfel> gpu = m.map.spareSurfels().downloadVector<GpuSurfel>(n);
    EXPECT_TRUE(n == 0 || std::memcmp(gpu.data(), cpu.data(), n * sizeof(GpuSurfel)) == 0);
    if (count == all) {
      EXPECT_GT(n, count / 4);
      EXPECT_LT(n, count * 3 / 4);
    }
  }
}

// A map far too small for the drive: creation drops what does not fit, capacity pressure evicts the
// surfels updated longest ago. Dropped and evicted counts, and every surfel, as the CPU decides.
TEST_F(GpuTest, KittiCapacityPressureMatchesCpu) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, kDrive);
  MapConfig config;
  // Room for the first scan and a part of the second: creation runs out of slots on most scans, and
  // the map is always under pressure (less than two scans of room), so eviction runs every scan.
  config.capacity = 45000;
  config.compact_every = 1;
  KittiMap m(ctx(), drive, config);
  SurfelDiff total;
  std::size_t dropped = 0, evicted = 0;
  for (std::uint32_t scan = 0; scan < 10; ++scan) {
    SCOPED_TRACE("scan " + std::to_string(scan));
    const StepResult r = updaterStep(m, scan);
    expectCountMatches(r.gpu.dropped_at_capacity, r.cpu.dropped_at_capacity, m.exact, "dropped at capacity");
    expectCountMatches(r.gpu.created, r.cpu.created, m.exact, "created");
    expectCountMatches(r.gpu.surfels_after, r.cpu.surfels_after, m.exact, "slots in use");
    const std::size_t gpu_evicted = countEvicted(r.before, r.gpu_after, r.gpu.evict_before);
    expectCountMatches(gpu_evicted, countEvicted(r.before, r.cpu_after, r.gpu.evict_before), m.exact,
                       "evicted");
    expectCountMatches(countRemoved(r.before, r.gpu_after), r.cpu.maintain.removed(), m.exact, "removed");
    expectSurfelsMatch(r.gpu_after, r.cpu_after, r.diff, m.exact, "at capacity");
    total.add(r.diff);
    dropped += r.gpu.dropped_at_capacity;
    evicted += gpu_evicted;
    std::printf(
        "scan %u: evict_before %u, created %u, dropped %u, removed stale %zu (by the eviction rule %u); %s\n",
        scan, r.gpu.evict_before, r.gpu.created, r.gpu.dropped_at_capacity, gpu_evicted,
        r.cpu.maintain.evicted, r.diff.summary().c_str());
  }
  EXPECT_GT(dropped, 1000u) << "the map must run full";
  EXPECT_GT(evicted, 1000u) << "capacity pressure must evict";
  std::printf("10 scans at capacity %u: dropped %zu, evicted %zu; %s\n", config.capacity, dropped, evicted,
              total.summary().c_str());
}

// A broken precondition of a CPU reference is the project's error type (a caller catching
// suma::Error sees it), not a std:: logic error.
TEST(MappingCpu, BrokenPreconditionsThrowSumaError) {
  const MapConstants k = mapConstantsCpu(MapConfig{}, SensorGeometry{});
  UpdateParams p{};
  p.num_surfels = 3;
  std::vector<GpuSurfel> two(2);
  EXPECT_THROW(maintainCpu(two, p, k), suma::Error);
  std::vector<GpuSurfel> three(3);
  UpdateWork work;  // associateCpu has not run: no association per pixel
  p.image.width = 4;
  p.image.height = 2;
  EXPECT_THROW(createCpu(three, RangeImage{}, p, k, work), suma::Error);
}

}  // namespace suma::mapping
