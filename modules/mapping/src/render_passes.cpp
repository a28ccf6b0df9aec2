#include "suma/mapping/render_passes.hpp"

#include <algorithm>
#include <cmath>

#include "suma/gpu/commands.hpp"
#include "suma/gpu/layouts.hpp"

namespace suma::mapping {

using shaders::glsl::RenderParams;

namespace {

std::size_t pixels(const SensorGeometry& g) { return static_cast<std::size_t>(g.width) * g.height; }

RenderParams params(const SurfelMap& map, const RenderRequest& req, const SensorGeometry& g) {
  RenderParams p{};
  p.T_view_world = gpu::toGpu(req.T_world_view.inverse());
  p.image = gpu::toGpu(g);
  p.num_surfels = map.size();
  p.mode = static_cast<std::uint32_t>(req.mode);
  p.active_since = req.active_since;
  p.max_splat_px = map.config().max_splat_px;
  p.min_stability = req.min_stability;
  p.points_only = req.points_only ? 1u : 0u;
  p.window_lo = req.window_lo;
  p.window_hi = req.window_hi;
  return p;
}

}  // namespace

std::vector<Eigen::Vector4f> rayTable(const SensorGeometry& geometry) {
  const auto g = gpu::toGpu(geometry);
  std::vector<Eigen::Vector4f> rays(pixels(geometry));
  const float pi = 3.14159265358979323846f;
  for (std::uint32_t v = 0; v < g.height; ++v) {
    for (std::uint32_t u = 0; u < g.width; ++u) {
      const float yaw = pi * (1.0f - 2.0f * (static_cast<float>(u) + 0.5f) / static_cast<float>(g.width));
      const float pitch =
          g.fov_up_rad - (static_cast<float>(v) + 0.5f) * g.fov_rad / static_cast<float>(g.height);
      rays[v * g.width + u] = Eigen::Vector4f(std::cos(pitch) * std::cos(yaw),
                                              std::cos(pitch) * std::sin(yaw), std::sin(pitch), 0.0f);
    }
  }
  return rays;
}

SensorGeometry modelGeometry(const SensorGeometry& sensor, double max_range_m) {
  SensorGeometry g = sensor;
  g.min_range_m = 0.0;
  g.max_range_m = max_range_m;
  return g;
}

ModelView::ModelView(const gpu::Context& ctx, const SensorGeometry& geometry, const char* name)
    : keys(ctx, pixels(geometry) * 8, gpu::MemoryUsage::DeviceLocal, std::string(name) + " keys"),
      vertices(ctx, pixels(geometry) * 16, gpu::MemoryUsage::DeviceLocal, std::string(name) + " vertices"),
      normals(ctx, pixels(geometry) * 16, gpu::MemoryUsage::DeviceLocal, std::string(name) + " normals"),
      indices(ctx, pixels(geometry) * 4, gpu::MemoryUsage::DeviceLocal, std::string(name) + " indices"),
      rays(ctx, pixels(geometry) * 16, gpu::MemoryUsage::DeviceLocal, std::string(name) + " rays"),
      ctx_(&ctx),
      geometry_(geometry),
      name_(name),
      view_poses_(std::make_unique<gpu::Buffer>(ctx, 1024 * sizeof(shaders::glsl::mat4),
                                                gpu::MemoryUsage::HostUpload, name_ + " view poses")),
      block_list_(ctx, name_ + " block list") {
  const auto table = rayTable(geometry);
  rays.upload(table.data(), table.size() * 16);
}

void ModelView::setView(const std::vector<Eigen::Isometry3d>& poses, const Eigen::Isometry3d& T_world_view) {
  const VkDeviceSize bytes = VkDeviceSize(poses.size()) * sizeof(shaders::glsl::mat4);
  if (view_poses_->size() < bytes) {  // grow geometrically: there is no limit on the number of scans
    VkDeviceSize capacity = view_poses_->size();
    while (capacity < bytes) capacity *= 2;
    view_poses_ =
        std::make_unique<gpu::Buffer>(*ctx_, capacity, gpu::MemoryUsage::HostUpload, name_ + " view poses");
  }
  const Eigen::Isometry3d T_view_world = T_world_view.inverse();
  staging_.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) staging_[i] = gpu::toGpu(T_view_world * poses[i]);
  if (!staging_.empty()) view_poses_->upload(staging_.data(), bytes);
}

RangeImage ModelView::download() const {
  RangeImage img;
  img.resize(geometry_.width, geometry_.height);
  vertices.download(img.vertices.data(), pixels(geometry_) * 16);
  normals.download(img.normals.data(), pixels(geometry_) * 16);
  indices.download(img.indices.data(), pixels(geometry_) * 4);
  return img;
}

std::vector<std::uint32_t> drawableBlocks(const SurfelMap& map, const RenderRequest& req) {
  std::vector<std::uint32_t> read;
  if (!req.block_bounds) read = map.blockBoundsInUse();
  const std::vector<std::uint32_t>& updated = req.block_bounds ? *req.block_bounds : read;  // upper bounds
  // A drawn surfel's lifetime [created, updated] meets [lo, hi]. An active view draws only surfels
  // updated since active_since; an inactive one only those updated (so created) before it.
  std::uint32_t lo = req.window_lo, hi = req.window_hi;
  if (req.mode == RenderMode::Active) lo = std::max(lo, req.active_since);
  if (req.mode == RenderMode::Inactive) {
    if (req.active_since == 0) return {};
    hi = std::min(hi, req.active_since - 1);
  }
  if (hi == 0xFFFFFFFFu) return selectBlocks(updated, [lo](std::uint32_t b) { return b >= lo; });
  const std::vector<std::uint32_t> oldest = map.blockOldestInUse();  // lower bounds of `created`
  std::vector<std::uint32_t> out;
  out.reserve(updated.size());
  for (std::uint32_t b = 0; b < updated.size() && b < oldest.size(); ++b) {
    if (updated[b] >= lo && oldest[b] <= hi) out.push_back(b);
  }
  return out;
}

SurfelRenderPass::SurfelRenderPass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/render", 6, sizeof(RenderParams), gpu::texelBindings(0, 1, 3, 4, 5)) {}

void SurfelRenderPass::record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req,
                              ModelView& view) const {
  view.setView(map.poses(), req.T_world_view);
  cmd.fill(view.keys, 0xFFFFFFFFu);
  cmd.barrier();
  const RenderParams p = params(map, req, view.geometry());
  view.blockList().set(drawableBlocks(map, req));
  const std::uint32_t groups = view.blockList().size();
  if (groups == 0) return;
  pipeline_.dispatch(
      cmd,
      {&map.surfels(), &view.viewPoses(), &view.keys, &view.rays, &view.blockList().buffer(), &view.keys}, p,
      groups);
}

ModelResolvePass::ModelResolvePass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/model_resolve", 7, sizeof(RenderParams), gpu::texelBindings(0, 1, 2, 6)) {}

void ModelResolvePass::record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req,
                              ModelView& view) const {
  const RenderParams p = params(map, req, view.geometry());
  pipeline_.dispatch(cmd,
                     {&map.surfels(), &view.viewPoses(), &view.keys, &view.vertices, &view.normals,
                      &view.indices, &view.rays},
                     p, gpu::ComputePipeline::groups(p.image.width, SUMA_WG_2D_X),
                     gpu::ComputePipeline::groups(p.image.height, SUMA_WG_2D_Y));
}

void ModelRenderer::record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req,
                           ModelView& view) const {
  render_.record(cmd, map, req, view);
  cmd.barrier();
  resolve_.record(cmd, map, req, view);
}

}  // namespace suma::mapping
