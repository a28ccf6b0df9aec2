#include "suma/mapping/map_updater.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/errors.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"

namespace suma::mapping {

using shaders::glsl::MapConstants;

const char* toString(UpdatePass pass) {
  switch (pass) {
    case UpdatePass::Render:
      return "update_render";
    case UpdatePass::Associate:
      return "associate";
    case UpdatePass::Update:
      return "update";
    case UpdatePass::Maintain:
      return "maintain";
    case UpdatePass::Create:
      return "create";
  }
  return "?";
}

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
      offload_(ctx, std::min<std::uint32_t>(kOffloadMaxBlocks, config.capacity / SUMA_WG_1D + 1)),
      ctx_(&ctx),
      work_(ctx, pixels_, config.capacity) {
  const MapConstants k = mapConstants(config, sensor);
  work_.constants.upload(&k, sizeof(k));
  const std::uint32_t none = 0xFFFFFFFFu;
  work_.first_dead.upload(&none, 4);
}

std::uint32_t MapUpdater::activeSince(std::uint32_t scan) const {
  return mapping::activeSince(config_, scan);
}

std::uint32_t MapUpdater::offloadActiveSince(std::uint32_t scan) const {
  // Surfels the tracking view of this scan renders (active at the last scan) always stay, and so do
  // those young enough for the unstable-age rule still to remove them (it would not on the host).
  return std::min(activeSince(scan > 0 ? scan - 1 : 0), unstableRuleSince(scan));
}

std::uint32_t MapUpdater::maintainSkipBelow(std::uint32_t scan) const {
  // An unstable surfel goes at the first scan it is older than unstable_max_age; its block must not
  // be skipped then, even when the active window is shorter than that age.
  return std::min(activeSince(scan), unstableRuleSince(scan));
}

std::uint32_t MapUpdater::unstableRuleSince(std::uint32_t scan) const {
  const std::uint32_t young = config_.unstable_max_age + 1;
  return scan > young ? scan - young : 0u;
}

bool MapUpdater::compactionDue(const SurfelMap& map, std::uint32_t scan) const {
  const bool periodic = config_.compact_every > 0 && scan > 0 && scan % config_.compact_every == 0;
  const bool offload = offloadEnabled() && config_.offload_every_scans > 0 && scan > 0 &&
                       scan % config_.offload_every_scans == 0;
  // Compact before the update can run into capacity pressure (which evicts surfels).
  const bool nearly_full = map.size() + 4 * pixels_ > map.capacity();
  // A capped offload goes on at the next scan (docs/decisions.md 112).
  return (periodic || offload || nearly_full || offload_incomplete_) &&
         (map.size() > 0 || (offload && map.offloaded() > 0));
}

bool MapUpdater::offloadUseful(const std::vector<std::uint32_t>& far) {
  if (may_hold_.size() < far.size()) may_hold_.resize(far.size(), 1);  // new scans' surfels are on the GPU
  for (std::size_t k = 0; k < far.size(); ++k) {
    if (far[k] != 0u && may_hold_[k] != 0) return true;
  }
  return false;
}

std::vector<std::uint32_t> MapUpdater::offloadBlocks(const SurfelMap& map, std::uint32_t active_since) const {
  // A surfel moves when its pose (= its creating scan) is far and it is inactive: created <= updated
  // < active_since. So a block can hold one only if a far pose that may still have surfels on the
  // GPU lies in its lifetimes [oldest, min(updated, active_since - 1)] (the block bounds; unknown
  // bounds cover everything). Prefix counts of those poses answer that per block in O(1).
  std::vector<std::uint32_t> movable(far_.size() + 1, 0);
  for (std::size_t k = 0; k < far_.size(); ++k) {
    const bool m = far_[k] != 0u && k < may_hold_.size() && may_hold_[k] != 0 && k < active_since;
    movable[k + 1] = movable[k] + (m ? 1u : 0u);
  }
  std::vector<std::uint32_t> blocks;
  if (movable.back() == 0 || active_since == 0) return blocks;
  const std::vector<std::uint32_t> updated = map.blockBoundsInUse();
  const std::vector<std::uint32_t> oldest = map.blockOldestInUse();
  const std::uint64_t last_pose = far_.size() - 1;
  for (std::uint32_t b = 0; b < updated.size() && b < oldest.size(); ++b) {
    if (oldest[b] == SUMA_BLOCK_EMPTY) continue;  // no live surfel written since the last rebuild
    const std::uint64_t lo = oldest[b];
    const std::uint64_t hi = std::min<std::uint64_t>({updated[b], active_since - 1u, last_pose});
    if (lo > hi || movable[hi + 1] == movable[lo]) continue;
    blocks.push_back(b);
    if (blocks.size() == offload_.maxBlocks()) break;  // the rest at the next compaction
  }
  return blocks;
}

std::vector<std::uint32_t> MapUpdater::nearHostPoseIds(const SurfelMap& map) const {
  std::vector<std::uint32_t> near;  // ascending pose id: a fixed order on the GPU
  const HostSurfelStore& store = map.hostStore();
  if (store.empty() || map.numPoses() == 0) return near;
  const Eigen::Vector3d sensor = map.pose(map.numPoses() - 1).translation();
  for (const std::uint32_t id : store.poseIds()) {
    if (id < map.numPoses() && withinRadius(map.pose(id), sensor, config_.active_area_radius_m))
      near.push_back(id);
  }
  return near;
}

std::uint64_t MapUpdater::returnLimit(const SurfelMap& map) const {
  // Room for the returning old map, leaving 8 scans of new surfels before capacity pressure (which
  // starts at 2 scans of room) so that returns never cause evictions.
  const std::uint64_t reserve = 8ull * pixels_;
  return map.capacity() > reserve ? map.capacity() - reserve : 0;
}

std::uint64_t MapUpdater::nearHostSurfels(const SurfelMap& map) const {
  std::uint64_t n = 0;
  for (const std::uint32_t id : nearHostPoseIds(map)) n += map.hostStore().groupSize(id);
  return n;
}

void MapUpdater::recordCompactionIfDue(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan) {
  if (!compactionDue(map, scan)) return;
  compaction_pending_ = true;
  compaction_input_ = map.size();
  compaction_first_ = 0;
  offload_slots_ = 0;
  // Due only to go on with a capped offload: no plain compaction or return check unless room is needed.
  const bool nearly_full = std::uint64_t{map.size()} + 4ull * pixels_ > map.capacity();
  const bool continuing = !(config_.compact_every > 0 && scan % config_.compact_every == 0) &&
                          !(config_.offload_every_scans > 0 && scan % config_.offload_every_scans == 0) &&
                          !nearly_full;
  // The offload leaves its surfels' slots empty (holes); a compaction from the lowest of them
  // reclaims them when room is needed: the map nearly full, too many holes, or the old map near the
  // sensor again that would not fit beside them (docs/decisions.md 112).
  bool reclaim = nearly_full || holes_ > map.capacity() / 8;
  std::uint32_t hole_from = first_hole_;
  if (offloadEnabled() && map.numPoses() > 0) {
    // Far flags from the current poses (corrections count) against the sensor: the last scan's pose.
    const Eigen::Vector3d sensor = map.pose(map.numPoses() - 1).translation();
    far_ = farPoseFlags(map.poses(), sensor, config_.active_area_radius_m + config_.offload_hysteresis_m);
    return_pending_ = !continuing;  // the host store's groups near the sensor again come back at finish()
    // The offload visits only the blocks that can hold a movable surfel, and moves them out of
    // their slots without moving the others (docs/decisions.md 55, 97, 112). It runs every
    // offload_every_scans scans, at every compaction while the map is over half full (the
    // returning old map needs the room), and until a capped list has been worked through.
    const bool offload_due = (config_.offload_every_scans > 0 && scan % config_.offload_every_scans == 0) ||
                             2ull * map.size() > map.capacity() || offload_incomplete_;
    const std::uint32_t active_since = offloadActiveSince(scan);
    const bool useful = offload_due && offloadUseful(far_);
    std::vector<std::uint32_t> blocks;
    if (useful) blocks = offloadBlocks(map, active_since);
    offload_incomplete_ = blocks.size() == offload_.maxBlocks();
    offload_clears_ = !offload_incomplete_;
    offload_active_since_ = active_since;
    if (!blocks.empty()) {
      if (far_.size() > far_capacity_ || !far_flags_) {
        far_capacity_ = std::max<std::uint32_t>(1024, far_capacity_);
        while (far_capacity_ < far_.size()) far_capacity_ *= 2;
        far_flags_ = std::make_unique<gpu::Buffer>(*ctx_, VkDeviceSize(far_capacity_) * 4,
                                                   gpu::MemoryUsage::HostUpload, "far poses");
      }
      far_flags_->upload(far_.data(), far_.size() * 4);
      hole_from = std::min(hole_from, blocks.front() * SUMA_WG_1D);
      offload_first_ = blocks.front() * SUMA_WG_1D;
      offload_slots_ = static_cast<std::uint32_t>(blocks.size()) * SUMA_WG_1D;
      offload_.record(cmd, map.surfels(), map.size(), std::move(blocks), *far_flags_,
                      static_cast<std::uint32_t>(far_.size()), active_since, map.blockBounds(),
                      map.blockOldest());
      offload_pending_ = true;
      cmd.barrier();
    } else if (useful && offload_clears_) {
      // Nothing movable on the GPU for the far poses before active_since: the same as an offload
      // that moved nothing.
      clearMayHold(active_since);
    }
    if (!reclaim && (holes_ > 0 || offload_pending_)) {
      reclaim = std::uint64_t{map.size()} + nearHostSurfels(map) > returnLimit(map);
    }
  }
  // Plain compaction from the block of the lowest removed slot on: the slots below hold live
  // surfels only (or the offload's holes, when no room is needed) and stay where they are
  // (docs/decisions.md 55).
  std::uint32_t first = continuing && !reclaim ? map.size() : std::min(dead_from_, map.size());
  if (reclaim) first = std::min(first, hole_from);
  first = first / SUMA_WG_1D * SUMA_WG_1D;
  if (first >= map.size()) {  // nothing removed since the last compaction
    compact_pending_ = false;
    return;
  }
  compaction_first_ = first;
  compact_pending_ = true;
  compact_.record(cmd, map.surfels(), map.size(), map.spareSurfels(), map.blockBounds(), map.blockOldest(),
                  work_, first);
  cmd.barrier();
  // The compacted tail is in the spare buffer from `first` on. Copy the shorter part: the tail back
  // behind the slots that stayed, or those slots over to the spare buffer, which then becomes the
  // map (a reclaim of the offload's low holes compacts most of the map: copying it back was a
  // second write of every surfel). The same slots either way.
  compaction_swaps_ = 2ull * first <= map.size();
  const VkDeviceSize bytes_below = VkDeviceSize(first) * sizeof(GpuSurfel);
  if (compaction_swaps_) {
    if (first > 0) cmd.copy(map.surfels(), map.spareSurfels(), bytes_below);
  } else {
    cmd.copy(map.spareSurfels(), map.surfels(), VkDeviceSize(map.size() - first) * sizeof(GpuSurfel),
             bytes_below, bytes_below);
  }
  resetFirstDead(cmd);
}

void MapUpdater::clearMayHold(std::uint32_t active_since) {
  // Only poses before active_since: the surfels of a later far pose are all active, and those are
  // in blocks the offload did not have to visit.
  for (std::size_t k = 0; k < far_.size() && k < active_since; ++k) {
    if (far_[k] != 0u) may_hold_[k] = 0;
  }
}

void MapUpdater::resetFirstDead(gpu::CommandBuffer& cmd) {
  cmd.fill(work_.first_dead, 0xFFFFFFFFu);
  cmd.barrier();
}

void MapUpdater::returnToGpu(SurfelMap& map, UpdateStats& stats) {
  HostSurfelStore& store = map.hostStore();
  const std::vector<std::uint32_t> near = nearHostPoseIds(map);
  if (near.empty()) return;
  const std::uint64_t limit = returnLimit(map);
  std::uint64_t room = limit > map.size() ? limit - map.size() : 0;
  // Which groups come back when not all fit: the nearest poses first (the loop closer's view of
  // the old map is centred on a candidate near the sensor), the farthest wait on the host; those
  // that come back are appended by ascending pose id, as when all fit (docs/decisions.md 114).
  const Eigen::Vector3d sensor = map.pose(map.numPoses() - 1).translation();
  std::vector<std::pair<double, std::size_t>> by_distance;
  by_distance.reserve(near.size());
  for (std::size_t k = 0; k < near.size(); ++k)
    by_distance.emplace_back((map.pose(near[k]).translation() - sensor).norm(), k);
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<std::vector<GpuSurfel>> going(near.size());
  bool full = false;
  for (const auto& [distance, k] : by_distance) {
    const std::uint32_t id = near[k];
    std::vector<GpuSurfel> group = store.take(id);
    // Surfels older than the eviction age would be removed by the next maintain pass: they stay.
    std::vector<GpuSurfel> go, stay;
    for (const GpuSurfel& s : group) (s.updated >= evict_before_ ? go : stay).push_back(s);
    if (full || go.size() > room) {
      if (!full) stats.return_deferred_nearest_m = distance;
      full = true;
      stats.return_deferred += static_cast<std::uint32_t>(go.size());
      store.put(id, std::move(group));  // the whole group stays, as it was
      continue;
    }
    room -= go.size();
    store.put(id, std::move(stay));
    going[k] = std::move(go);
  }
  std::vector<GpuSurfel> back;
  for (std::size_t k = 0; k < near.size(); ++k) {
    if (!going[k].empty() && near[k] < may_hold_.size()) may_hold_[near[k]] = 1;
    back.insert(back.end(), going[k].begin(), going[k].end());
  }
  if (back.empty()) return;
  map.append(back);
  stats.returned = static_cast<std::uint32_t>(back.size());
}

void MapUpdater::recordUpdate(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan,
                              const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
                              ModelView& view, gpu::GpuTimer* timer) {
  auto scope = [&](UpdatePass pass) {
    if (timer) timer->begin(cmd, toString(pass));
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
  const std::vector<std::uint32_t> bounds = map.blockBoundsInUse();  // one read for render and maintain
  req.block_bounds = &bounds;
  scope(UpdatePass::Render);
  renderer_.record(cmd, map, req, view);
  done();

  UpdateParams p{};
  p.image = gpu::toGpu(sensor_);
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
  p.skip_below = maintainSkipBelow(scan);
  scope(UpdatePass::Associate);
  associate_.record(cmd, p, data_vertices, data_normals, view.indices, view.vertices, view.normals,
                    map.surfels(), work_);
  done();
  scope(UpdatePass::Update);
  update_.record(cmd, p, data_vertices, data_normals, map.surfels(), view.viewPoses(), map.blockBounds(),
                 work_);
  done();
  scope(UpdatePass::Maintain);
  // The bounds as the index map saw them: every block the update raises to this scan was active
  // already (the index map draws active surfels only), so the list covers every change.
  maintain_.record(cmd, p, map.surfels(), bounds, work_);
  done();
  scope(UpdatePass::Create);
  create_.record(cmd, p, data_vertices, data_normals, map.surfels(), map.blockBounds(), map.blockOldest(),
                 work_);
  done();
  pending_ = UpdateStats{};
  pending_.surfels_before = map.size();
  pending_.evict_before = evict_before_;
  update_pending_ = true;
}

UpdateStats MapUpdater::finish(SurfelMap& map) {
  UpdateStats stats = pending_;
  if (compaction_pending_ && offload_pending_) {
    const OffloadPass::Counts c = offload_.counts();
    if (c.moved > 0) {
      map.hostStore().add(offload_.moved());
      holes_ += c.moved;
      first_hole_ = std::min(first_hole_, offload_first_);
    }
    // Far poses keep surfels on the GPU only where those were still active: when none was, no far
    // pose before active_since holds any now, and the offload is not needed again until one does.
    if (c.far_kept == 0 && offload_clears_) clearMayHold(offload_active_since_);
    stats.offloaded = c.moved;
    offload_pending_ = false;
    stats.compacted = true;
    stats.compacted_slots = offload_slots_;
    stats.offload_slots = offload_slots_;
  }
  if (compaction_pending_ && compact_pending_) {
    const std::uint32_t count = CompactPass::compactedCount(work_, compaction_input_, compaction_first_);
    if (compaction_swaps_) {
      map.swapAfterCompaction(count);
    } else {
      map.setSize(count);
    }
    if (compaction_first_ <= first_hole_) {  // every hole was at or above the compaction's start
      holes_ = 0;
      first_hole_ = kNoHole;
    }
    compact_pending_ = false;
    stats.compacted = true;
    stats.compacted_slots += compaction_input_ - compaction_first_;
  }
  if (compaction_pending_ && return_pending_) {
    returnToGpu(map, stats);
    stats.compacted = true;
  }
  compaction_pending_ = false;
  return_pending_ = false;
  if (update_pending_) {
    const std::uint32_t wanted = SurfelCreatePass::newCount(work_, pixels_);
    const std::uint32_t kept = std::min(wanted, map.capacity());
    stats.created = kept - stats.surfels_before;
    stats.dropped_at_capacity = wanted - kept;
    map.setSize(kept);
    stats.surfels_after = kept;
    update_pending_ = false;
  }
  work_.first_dead.download(&dead_from_, 4);  // maintain's removals since the last reset
  pending_ = UpdateStats{};
  stats.host_surfels = map.offloaded();
  stats.host_bytes = map.offloadedBytes();
  return stats;
}

}  // namespace suma::mapping
