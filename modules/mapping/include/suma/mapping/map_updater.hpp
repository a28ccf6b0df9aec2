#pragma once
// Paper step 5, front door: integrate the current scan's vertex/normal maps into the surfel map at
// its pose. Records render (index map at the new pose), associate, update, maintain and create in
// one command buffer; finish() reads back the new surfel count after the submission.
#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "suma/core/sensor.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/mapping/surfel_map.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

struct UpdateStats {
  std::uint32_t surfels_before = 0;
  std::uint32_t surfels_after = 0;   ///< slots in use (live + removed-not-yet-compacted)
  std::uint32_t created = 0;
  std::uint32_t dropped_at_capacity = 0;  ///< new surfels that did not fit
  std::uint32_t evict_before = 0;         ///< > 0: capacity pressure evicted surfels not updated since this scan
  bool compacted = false;
};

class MapUpdater {
 public:
  MapUpdater(const gpu::Context& ctx, const SensorGeometry& sensor, const MapConfig& config);

  /// Compaction is due every config.compact_every scans, or when the map nearly fills.
  bool compactionDue(const SurfelMap& map, std::uint32_t scan) const;

  /// Records compaction when it is due (every config.compact_every scans, or when nearly full).
  /// Call at the start of a command buffer; finish() completes it.
  void recordCompactionIfDue(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan);

  /// Records step 5 for scan `scan` (map.setPose(scan, ...) done) with the data maps in the sensor
  /// frame. `view` is the scratch model view for the index map at the new pose.
  /// With `timer`, each pass gets a scope (update_render, associate, update, maintain, create).
  void recordUpdate(gpu::CommandBuffer& cmd, SurfelMap& map, std::uint32_t scan, const gpu::Buffer& data_vertices,
                    const gpu::Buffer& data_normals, ModelView& view, gpu::GpuTimer* timer = nullptr);

  /// After the submission: read back counts, update the map's size.
  UpdateStats finish(SurfelMap& map);

  const ModelRenderer& renderer() const { return renderer_; }
  std::uint32_t activeSince(std::uint32_t scan) const;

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
  UpdateBuffers work_;
  UpdateStats pending_;
  bool compaction_pending_ = false;
  std::uint32_t compaction_input_ = 0;
  bool update_pending_ = false;
  std::uint32_t evict_before_ = 0;  ///< raised while the map is nearly full, oldest surfels first
};

}  // namespace suma::mapping
