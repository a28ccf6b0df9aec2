#pragma once
// Paper step 5, front door: integrate the current scan's vertex/normal maps into the surfel map at
// its pose. Records render (index map at the new pose), associate, update, maintain and create in
// one command buffer; finish() reads back the new surfel count after the submission.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/mapping/surfel_map.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

/// The passes of one map update, in recording order; recordUpdate names its timer scopes with
/// toString (update_render, associate, update, maintain, create).
enum class UpdatePass : std::uint8_t { Render, Associate, Update, Maintain, Create };
inline constexpr std::size_t kUpdatePassCount = 5;
const char* toString(UpdatePass pass);

struct UpdateStats {
  std::uint32_t surfels_before = 0;  ///< slots in use when the update was recorded: those it runs over
  std::uint32_t surfels_after = 0;   ///< slots in use (live + removed-not-yet-compacted)
  std::uint32_t created = 0;
  std::uint32_t dropped_at_capacity = 0;  ///< new surfels that did not fit
  std::uint32_t evict_before = 0;  ///< > 0: capacity pressure evicted surfels not updated since this scan
  bool compacted = false;
  std::uint32_t compacted_slots = 0;  ///< slots the compaction ran over (its input), when compacted
  std::uint32_t offload_slots = 0;    ///< of those, the slots of the blocks the offload visited
  // Active area (MapConfig::active_area_radius_m), decided at compaction:
  std::uint32_t offloaded = 0;        ///< surfels moved to host memory by this compaction
  std::uint32_t returned = 0;         ///< host-held surfels uploaded back by this compaction
  std::uint32_t return_deferred = 0;  ///< host-held surfels back in the area that did not fit (capacity):
                                      ///< the caller decides whether to warn
  double return_deferred_nearest_m = 0.0;  ///< with return_deferred: the nearest deferred pose's
                                           ///< distance from the sensor (nearest return first)
  std::uint64_t host_surfels = 0;  ///< surfels held on the host after this step (SurfelMap::offloaded())
  std::uint64_t host_bytes = 0;    ///< their payload bytes (SurfelMap::offloadedBytes())
};

class MapUpdater {
 public:
  MapUpdater(const gpu::Context& ctx, const SensorGeometry& sensor, const MapConfig& config);

  /// Compaction is due every config.compact_every scans, every config.offload_every_scans scans
  /// (with an active area: the offload's period; returns are checked at every compaction), or when
  /// the map nearly fills. The offload itself runs on its period or while the map is over half full.
  bool compactionDue(const SurfelMap& map, std::uint32_t scan) const;
  /// Whether compaction runs the active-area offload / return (active_area_radius_m > 0).
  bool offloadEnabled() const { return config_.active_area_radius_m > 0.0; }

  /// Records compaction when it is due (every config.compact_every scans, or when nearly full).
  /// Call at the start of a command buffer; finish() completes it. With an active area, the
  /// offload first takes the inactive surfels created at poses farther than active_area_radius_m +
  /// offload_hysteresis_m from the sensor (the pose of the last scan in `map`) out of their slots,
  /// visiting only the blocks that can hold one (OffloadPass; their slots stay empty until a
  /// compaction that needs the room reclaims them); finish() downloads them (one range) into
  /// map.hostStore() and uploads host-held surfels whose pose is within active_area_radius_m again
  /// (appended, by pose id, as far as capacity allows).
  void recordCompactionIfDue(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan);

  /// Records step 5 for scan `scan` (map.setPose(scan, ...) done) with the data maps in the sensor
  /// frame. `view` is the scratch model view for the index map at the new pose.
  /// With `timer`, each pass gets a scope named toString(UpdatePass).
  void recordUpdate(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan,
                    const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals, ModelView& view,
                    gpu::GpuTimer* timer = nullptr);

  /// After the submission: read back counts, update the map's size.
  UpdateStats finish(SurfelMap& map);

  const ModelRenderer& renderer() const { return renderer_; }
  std::uint32_t activeSince(std::uint32_t scan) const;
  /// Maintain skips blocks of surfels all updated before this (block bounds, docs/decisions.md 33).
  std::uint32_t maintainSkipBelow(std::uint32_t scan) const;
  /// Compaction before scan `scan` offloads only surfels updated before this scan (the tracking
  /// window of the last scan, and no surfel the unstable-age rule may still remove).
  std::uint32_t offloadActiveSince(std::uint32_t scan) const;
  /// Surfels created at or after this scan may still be removed by the unstable-age rule.
  std::uint32_t unstableRuleSince(std::uint32_t scan) const;

 private:
  const MapConfig config_;
  SensorGeometry sensor_;
  std::uint32_t pixels_;
  ModelRenderer renderer_;
  AssociatePass associate_;
  SurfelUpdatePass update_;
  MaintainPass maintain_;
  SurfelCreatePass create_;
  CompactPass compact_;
  OffloadPass offload_;
  const gpu::Context* ctx_;
  std::unique_ptr<gpu::Buffer> far_flags_;  ///< uint per pose: 1 = far (host-computed per offload)
  std::uint32_t far_capacity_ = 0;
  bool offload_pending_ = false;
  std::vector<std::uint32_t> far_;  ///< far flags of the pending offload check
  /// Per pose: may still have surfels on the GPU (1 from its scan on; 0 after an offload moved all
  /// of its surfels; 1 again when some return). The offload pass runs only for a far pose with 1.
  std::vector<char> may_hold_;
  bool offloadUseful(const std::vector<std::uint32_t>& far);
  /// The blocks that may hold a surfel the offload moves (ascending, at most the pass's maximum).
  std::vector<std::uint32_t> offloadBlocks(const SurfelMap& map, std::uint32_t active_since) const;
  /// may_hold_ = 0 for the far poses before active_since (none of their surfels is on the GPU).
  void clearMayHold(std::uint32_t active_since);
  /// Pose ids (ascending) of the host-held groups whose pose is within the active area of the
  /// sensor (the last scan's pose): what a return brings back.
  std::vector<std::uint32_t> nearHostPoseIds(const SurfelMap& map) const;
  /// Their surfels.
  std::uint64_t nearHostSurfels(const SurfelMap& map) const;
  /// Slots in use up to which returns fill the map (capacity less 8 scans of new surfels).
  std::uint64_t returnLimit(const SurfelMap& map) const;
  static constexpr std::uint32_t kNoHole = 0xFFFFFFFFu;
  /// Blocks one offload visits at most (262,144 slots, 12.6 MB of staging): a longer list goes on
  /// at the next scans, so that no scan pays for a whole returning old map leaving at once.
  static constexpr std::uint32_t kOffloadMaxBlocks = 1024;
  /// Slots the offload emptied and no compaction has reclaimed yet (an upper bound), and the
  /// lowest slot that may be one of them (docs/decisions.md 112).
  std::uint64_t holes_ = 0;
  std::uint32_t first_hole_ = kNoHole;
  bool offload_incomplete_ = false;  ///< the last offload's list was capped: the rest at the next compaction
  bool offload_clears_ = false;      ///< the pending offload listed every block it had to (not capped)
  std::uint32_t offload_active_since_ = 0;
  std::uint32_t offload_first_ = 0;  ///< first slot of the pending offload's first block
  std::uint32_t offload_slots_ = 0;  ///< slots of the pending offload's blocks
  void returnToGpu(SurfelMap& map, UpdateStats& stats);
  void resetFirstDead(gpu::CommandBuffer& cmd);
  UpdateBuffers work_;
  UpdateStats pending_;
  bool compaction_pending_ = false;  ///< a compaction step (compaction, offload and / or return) recorded
  bool compact_pending_ = false;     ///< the plain compaction ran (from compaction_first_)
  bool return_pending_ = false;      ///< host-held groups near the sensor come back at finish()
  std::uint32_t compaction_input_ = 0;
  std::uint32_t compaction_first_ = 0;  ///< first slot the plain compaction ran over
  bool compaction_swaps_ = false;       ///< the spare buffer becomes the map (slots below first copied)
  /// Lowest slot that may hold a removed surfel (maintain's atomicMin, read at finish()): the
  /// compaction starts at its block. Removals happen in maintain only.
  std::uint32_t dead_from_ = 0;
  bool update_pending_ = false;
  std::uint32_t evict_before_ = 0;  ///< raised while the map is nearly full, oldest surfels first
};

}  // namespace suma::mapping
