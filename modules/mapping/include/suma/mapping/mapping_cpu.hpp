#pragma once
// CPU references of the mapping shaders, the same float arithmetic in the same order, for tests and
// debugging:
//   renderCpu         shaders/mapping/render.comp + model_resolve.comp (paper steps 3a, 5a)
//   associateCpu      mapping/associate.comp                                  (step 5b)
//   updateSurfelsCpu  mapping/update.comp                                     (step 5c)
//   maintainCpu       mapping/maintain.comp                                   (step 5d)
//   createCpu         mapping/create_count.comp + scan_groups.comp + create_write.comp (step 5e)
//   updateCpu         all four in MapUpdater's order: associate, update, maintain, create (5b-5e)
//   compactCpu        mapping/compact_count.comp + scan_groups.comp + compact_scatter.comp (step 5e)
//   offloadCpu        mapping/offload_count.comp + scan_groups.comp + offload_scatter.comp (step 5f)
// The passes are deterministic on the GPU (64-bit atomicMin bids, prefix sums in pixel order), so
// the CPU visits pixels and surfels in index order and gets the same decisions. Tolerances against
// the GPU: modules/mapping/README.md.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/range_image.hpp"
#include "suma/core/sensor.hpp"
#include "suma/mapping/map_config.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/mapping/surfel_map.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::mapping {

using shaders::glsl::MapConstants;
using shaders::glsl::UpdateParams;

/// Renders `surfels` (all slots; dead ones are skipped) with poses T_world_scan per pose id.
RangeImage renderCpu(const std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                     const RenderRequest& req, const SensorGeometry& geometry, std::uint32_t max_splat_px);

// ---- Map update (paper step 5) --------------------------------------------------------------
//
// `surfels` is the slot array in use, surfels[0, p.num_surfels), dead slots included, exactly as the
// GPU buffer holds it (map.surfels().downloadVector<GpuSurfel>(map.size()); not SurfelMap::download(),
// which drops dead slots and so renumbers the surfels the index map refers to). `view_poses` are
// T_view_scan per pose id as the shaders read them (viewPosesCpu). `data` holds the scan's vertex
// and normal maps in the sensor (= view) frame; `model_indices` is the index map of the update
// render (points_only, active surfels, at the scan's pose).

/// MapConstants as MapUpdater uploads them (float from the double configuration).
MapConstants mapConstantsCpu(const MapConfig& config, const SensorGeometry& sensor);

/// T_view_scan of every pose as float column-major matrices, as ModelView::setView computes them
/// (composed in double, then rounded).
std::vector<shaders::glsl::mat4> viewPosesCpu(const std::vector<Eigen::Isometry3d>& poses,
                                              const Eigen::Isometry3d& T_world_view);

/// The per-update scratch state, the CPU twin of UpdateBuffers (claims, assoc, the creation total).
struct UpdateWork {
  std::vector<std::uint32_t> assoc;   ///< per pixel: surfel index, SUMA_ASSOC_NONE or SUMA_ASSOC_CREATE
  std::vector<std::uint64_t> claims;  ///< per surfel in use: min(distance bits << 32 | pixel), ~0 unclaimed
  std::uint32_t wanted = 0;           ///< slots in use after creation, before clamping to the capacity
};

/// Removals of one maintain pass, by the first rule that applies (in the shader's order).
struct MaintainCounts {
  std::uint32_t penalized = 0;         ///< contradicted, not updated this scan: stability lowered
  std::uint32_t removed_unstable = 0;  ///< stability below stability_remove
  std::uint32_t removed_old = 0;       ///< unstable and older than unstable_max_age
  std::uint32_t evicted = 0;           ///< updated before evict_before (capacity pressure), none of the above
  std::uint32_t removed() const { return removed_unstable + removed_old + evicted; }
};

/// associate.comp: fills work.assoc and work.claims (resized), sets SUMA_SURFEL_PENALTY on
/// contradicted surfels. Throws suma::Error for an index map entry outside the slots.
void associateCpu(std::vector<GpuSurfel>& surfels, const std::vector<shaders::glsl::mat4>& view_poses,
                  const RangeImage& data, const std::vector<std::uint32_t>& model_indices,
                  const UpdateParams& p, const MapConstants& k, UpdateWork& work);

/// update.comp: the winning bid of each claimed surfel updates it. Returns the surfels updated.
std::uint32_t updateSurfelsCpu(std::vector<GpuSurfel>& surfels,
                               const std::vector<shaders::glsl::mat4>& view_poses, const RangeImage& data,
                               const UpdateParams& p, const MapConstants& k, const UpdateWork& work);

/// maintain.comp over surfels[0, p.num_surfels).
MaintainCounts maintainCpu(std::vector<GpuSurfel>& surfels, const UpdateParams& p, const MapConstants& k);

/// Creation passes: new surfels in pixel order from slot p.num_surfels on, up to p.capacity.
/// Sets work.wanted; `surfels` ends with min(wanted, capacity) slots.
void createCpu(std::vector<GpuSurfel>& surfels, const RangeImage& data, const UpdateParams& p,
               const MapConstants& k, UpdateWork& work);

/// Counts of one CPU map update (the fields of MapUpdater's UpdateStats that it decides).
struct CpuUpdateStats {
  std::uint32_t surfels_before = 0;
  std::uint32_t surfels_after = 0;  ///< slots in use, as UpdateStats::surfels_after
  std::uint32_t created = 0;
  std::uint32_t dropped_at_capacity = 0;
  std::uint32_t updated = 0;  ///< surfels a measurement updated
  MaintainCounts maintain;
};

/// One full map update in MapUpdater's order: associate, update, maintain, create. `surfels` must
/// hold exactly p.num_surfels slots. With `work`, the scratch state is left there for inspection.
CpuUpdateStats updateCpu(std::vector<GpuSurfel>& surfels, const std::vector<shaders::glsl::mat4>& view_poses,
                         const RangeImage& data, const std::vector<std::uint32_t>& model_indices,
                         const UpdateParams& p, const MapConstants& k, UpdateWork* work = nullptr);

/// The same, rendering the index map itself with renderCpu (points_only, active surfels at
/// poses[p.scan], model range and window from `config`), as MapUpdater::recordUpdate does.
CpuUpdateStats updateCpu(std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                         const RangeImage& data, const UpdateParams& p, const MapConfig& config,
                         const SensorGeometry& sensor, UpdateWork* work = nullptr);

/// Compaction: the live surfels of `slots`, order kept (CompactPass).
std::vector<GpuSurfel> compactCpu(const std::vector<GpuSurfel>& slots);

/// The active-area offload in place (OffloadPass): of the listed blocks (ascending) of `slots`, the
/// live surfels whose pose is flagged in `far` (farPoseFlags) and that are inactive (updated <
/// active_since) are returned in slot order and removed from `slots` (flags cleared); the other
/// slots are not changed.
std::vector<GpuSurfel> offloadCpu(std::vector<GpuSurfel>& slots, const std::vector<std::uint32_t>& blocks,
                                  const std::vector<std::uint32_t>& far, std::uint32_t active_since);

}  // namespace suma::mapping
