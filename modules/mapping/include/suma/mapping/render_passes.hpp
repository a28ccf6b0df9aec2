#pragma once
// Paper step 3 (and 5): render the surfel map at a view pose into model vertex, normal and index
// maps. Two passes: SurfelRenderPass splats surfels into depth/index keys, ModelResolvePass turns
// the winners into maps.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/range_image.hpp"
#include "suma/core/sensor.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/mapping/block_list.hpp"
#include "suma/mapping/surfel_map.hpp"

namespace suma::mapping {

enum class RenderMode : std::uint32_t {
  Active = SUMA_RENDER_ACTIVE,
  Inactive = SUMA_RENDER_INACTIVE,
  All = SUMA_RENDER_ALL
};

/// What a render draws and from where.
struct RenderRequest {
  Eigen::Isometry3d T_world_view = Eigen::Isometry3d::Identity();
  RenderMode mode = RenderMode::Active;
  std::uint32_t active_since = 0;  ///< surfels with updated >= this are active
  float min_stability = -1e30f;    ///< draw only surfels at least this stable (log-odds)
  bool points_only = false;        ///< surfel centres only, one pixel each (the update's index map)
  /// Draw only surfels whose lifetime [created, updated] meets [window_lo, window_hi]: the loop
  /// closer's old view, the map as it was around its candidate (docs/decisions.md 96). Blocks whose
  /// bounds (SurfelMap::blockBounds, blockOldest) show no such surfel are not dispatched.
  std::uint32_t window_lo = 0;
  std::uint32_t window_hi = 0xFFFFFFFFu;
  /// The map's block bounds (SurfelMap::blockBoundsInUse) when the caller has read them already for
  /// this submission; else an active render reads them itself.
  const std::vector<std::uint32_t>* block_bounds = nullptr;
};

/// The blocks of `map` a render of `req` may draw something in, by the block bounds (ascending):
/// what SurfelRenderPass dispatches.
std::vector<std::uint32_t> drawableBlocks(const SurfelMap& map, const RenderRequest& req);

/// The rendered maps of one view (buffers on the GPU), in the view frame.
class ModelView {
 public:
  ModelView(const gpu::Context& ctx, const SensorGeometry& geometry, const char* name);
  const SensorGeometry& geometry() const { return geometry_; }
  gpu::Buffer keys, vertices, normals, indices;
  gpu::Buffer rays;  ///< unit ray through each pixel centre (constant, filled at construction)
  RangeImage download() const;

  /// T_view_scan for every scan of `poses` (T_world_scan), computed in double on the host for the
  /// view at T_world_view and uploaded, one mat4 per scan: the render passes, and the update's
  /// associate and update passes, read it (one matrix per surfel instead of two products in float).
  /// SurfelRenderPass::record sets it; render a view at most once per submission.
  void setView(const std::vector<Eigen::Isometry3d>& poses, const Eigen::Isometry3d& T_world_view);
  const gpu::Buffer& viewPoses() const { return *view_poses_; }
  /// The blocks an active render of this view dispatches (set by SurfelRenderPass::record).
  BlockList& blockList() { return block_list_; }
  const BlockList& blockList() const { return block_list_; }

 private:
  const gpu::Context* ctx_;
  SensorGeometry geometry_;
  std::string name_;
  std::unique_ptr<gpu::Buffer> view_poses_;  ///< host-visible, grown geometrically with the scans
  std::vector<shaders::glsl::mat4> staging_;
  BlockList block_list_;
};

/// Unit ray (view frame) through the centre of every pixel, row-major, w = 0: the table the render
/// passes read (and the CPU reference uses).
std::vector<Eigen::Vector4f> rayTable(const SensorGeometry& geometry);

/// The image geometry of model views: the sensor's, with the model depth range (0 .. max range).
SensorGeometry modelGeometry(const SensorGeometry& sensor, double max_range_m);

class SurfelRenderPass {
 public:
  explicit SurfelRenderPass(const gpu::Context& ctx);
  /// Clears view.keys and splats the map's surfels into it.
  void record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req, ModelView& view) const;

 private:
  gpu::ComputePipeline pipeline_;
};

class ModelResolvePass {
 public:
  explicit ModelResolvePass(const gpu::Context& ctx);
  void record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req, ModelView& view) const;

 private:
  gpu::ComputePipeline pipeline_;
};

/// Both passes with a barrier between: the usual way to get a model view.
class ModelRenderer {
 public:
  explicit ModelRenderer(const gpu::Context& ctx) : render_(ctx), resolve_(ctx) {}
  void record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req, ModelView& view) const;

 private:
  SurfelRenderPass render_;
  ModelResolvePass resolve_;
};

}  // namespace suma::mapping
