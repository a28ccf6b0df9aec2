#include "suma/mapping/map_updater.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::mapping {

using shaders::glsl::MapConstants;

namespace {

MapConstants constants(const MapConfig& c, const SensorGeometry& g) {
  MapConstants k{};
  k.max_distance_m = static_cast<float>(c.max_distance_m);
  k.min_normal_cos = static_cast<float>(std::cos(c.max_normal_angle_deg * M_PI / 180.0));
  k.pixel_angle_rad = static_cast<float>(g.pixelAngleRad());
  k.p_stable = static_cast<float>(c.p_stable);
  k.inv_sigma_angle2 = static_cast<float>(1.0 / (c.sigma_angle_rad * c.sigma_angle_rad));
  k.inv_sigma_dist2 = static_cast<float>(1.0 / (c.sigma_distance_m * c.sigma_distance_m));
  k.stability_max = static_cast<float>(c.stability_max);
  k.stability_stable = static_cast<float>(c.stability_stable);
  k.stability_remove = static_cast<float>(c.stability_remove);
  k.stability_penalty = static_cast<float>(c.stability_penalty);
  k.min_radius_m = static_cast<float>(c.min_radius_m);
  k.max_radius_m = static_cast<float>(c.max_radius_m);
  return k;
}

}  // namespace

MapUpdater::MapUpdater(const gpu::Context& ctx, const SensorGeometry& sensor, const MapConfig& config)
    : config_(config),
      sensor_(sensor),
      pixels_(static_cast<std::uint32_t>(sensor.width * sensor.height)),
      renderer_(ctx),
      associate_(ctx),
      update_(ctx),
      maintain_(ctx),
      create_(ctx),
      compact_(ctx),
      work_(ctx, pixels_, config.capacity) {
  const MapConstants k = constants(config, sensor);
  work_.constants.upload(&k, sizeof(k));
}

std::uint32_t MapUpdater::activeSince(std::uint32_t scan) const {
  return scan >= config_.active_window_scans ? scan - config_.active_window_scans + 1 : 0;
}

bool MapUpdater::compactionDue(const SurfelMap& map, std::uint32_t scan) const {
  const bool periodic = config_.compact_every > 0 && scan > 0 && scan % config_.compact_every == 0;
  // Compact before the update can run into capacity pressure (which evicts surfels).
  const bool nearly_full = map.size() + 4 * pixels_ > map.capacity();
  return (periodic || nearly_full) && map.size() > 0;
}

void MapUpdater::recordCompactionIfDue(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan) {
  if (!compactionDue(map, scan)) return;
  compact_.record(cmd, map.surfels(), map.size(), map.spareSurfels(), work_);
  cmd.barrier();
  compaction_pending_ = true;
  compaction_input_ = map.size();
}

void MapUpdater::recordUpdate(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan,
                              const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals, ModelView& view,
                              gpu::GpuTimer* timer) {
  auto scope = [&](const char* name) {
    if (timer) timer->begin(cmd, name);
  };
  auto done = [&] {
    cmd.barrier();
    if (timer) timer->end(cmd);
  };
  if (compaction_pending_) {
    throw Error("MapUpdater: submit and finish() the compaction before recording an update");
  }
  RenderRequest req;
  req.T_world_view = map.pose(scan);
  req.mode = RenderMode::Active;
  req.active_since = activeSince(scan);
  req.points_only = true;  // associate each measurement with the surfel whose centre falls in its pixel
  scope("update_render");
  renderer_.record(cmd, map, req, view);
  done();

  UpdateParams p{};
  p.image = preprocess::toGpu(sensor_);
  p.scan = scan;
  p.num_surfels = map.size();
  p.capacity = map.capacity();
  p.unstable_max_age = config_.unstable_max_age;
  // Capacity pressure (less than two scans of room after compaction): evict the surfels updated
  // longest ago. First the oldest quarter of the inactive (old) map on each scan the pressure lasts,
  // so that loop closure keeps as much of the old map as fits; when no inactive surfel is left,
  // halve the kept window on each scan.
  if (map.size() + 2 * pixels_ > map.capacity()) {
    const std::uint32_t inactive = activeSince(scan);
    if (evict_before_ < inactive) {
      evict_before_ += std::max<std::uint32_t>(1, (inactive - evict_before_ + 3) / 4);
    } else {
      evict_before_ = scan - (scan - evict_before_) / 2;
    }
  }
  p.evict_before = evict_before_;
  scope("associate");
  associate_.record(cmd, p, data_vertices, data_normals, view.indices, map.surfels(), map.viewPoseBuffer(), work_);
  done();
  scope("update");
  update_.record(cmd, p, data_vertices, data_normals, map.surfels(), map.viewPoseBuffer(), work_);
  done();
  scope("maintain");
  maintain_.record(cmd, p, map.surfels(), work_);
  done();
  scope("create");
  create_.record(cmd, p, data_vertices, data_normals, map.surfels(), work_);
  done();
  pending_ = UpdateStats{};
  pending_.surfels_before = map.size();
  pending_.evict_before = evict_before_;
  update_pending_ = true;
}

UpdateStats MapUpdater::finish(SurfelMap& map) {
  UpdateStats stats = pending_;
  if (compaction_pending_) {
    map.swapAfterCompaction(CompactPass::compactedCount(work_, compaction_input_));
    compaction_pending_ = false;
    stats.compacted = true;
  }
  if (update_pending_) {
    const std::uint32_t wanted = SurfelCreatePass::newCount(work_, pixels_);
    const std::uint32_t kept = std::min(wanted, map.capacity());
    stats.created = kept - stats.surfels_before;
    stats.dropped_at_capacity = wanted - kept;
    map.setSize(kept);
    stats.surfels_after = kept;
    update_pending_ = false;
  }
  pending_ = UpdateStats{};
  return stats;
}

}  // namespace suma::mapping
