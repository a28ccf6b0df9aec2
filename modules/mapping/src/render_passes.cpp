#include "suma/mapping/render_passes.hpp"

#include <cmath>

#include "suma/gpu/commands.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::mapping {

using shaders::glsl::RenderParams;

namespace {

std::size_t pixels(const SensorGeometry& g) { return static_cast<std::size_t>(g.width) * g.height; }

RenderParams params(const SurfelMap& map, const RenderRequest& req, const SensorGeometry& g) {
  RenderParams p{};
  p.T_view_world = preprocess::toGpu(req.T_world_view.inverse());
  p.image = preprocess::toGpu(g);
  p.num_surfels = map.size();
  p.mode = static_cast<std::uint32_t>(req.mode);
  p.active_since = req.active_since;
  p.max_splat_px = map.config().max_splat_px;
  p.min_stability = req.min_stability;
  p.points_only = req.points_only ? 1u : 0u;
  p.skip_blocks = req.mode == RenderMode::Active ? 1u : 0u;
  return p;
}

}  // namespace

std::vector<Eigen::Vector4f> rayTable(const SensorGeometry& geometry) {
  const auto g = preprocess::toGpu(geometry);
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
      geometry_(geometry) {
  const auto table = rayTable(geometry);
  rays.upload(table.data(), table.size() * 16);
}

RangeImage ModelView::download() const {
  RangeImage img;
  img.resize(geometry_.width, geometry_.height);
  vertices.download(img.vertices.data(), pixels(geometry_) * 16);
  normals.download(img.normals.data(), pixels(geometry_) * 16);
  indices.download(img.indices.data(), pixels(geometry_) * 4);
  return img;
}

SurfelRenderPass::SurfelRenderPass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/render", 5, sizeof(RenderParams), gpu::texelBindings(0, 1, 3, 4)) {}

void SurfelRenderPass::record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req,
                              ModelView& view) const {
  map.setView(req.T_world_view);
  cmd.fill(view.keys, 0xFFFFFFFFu);
  cmd.barrier();
  const RenderParams p = params(map, req, view.geometry());
  pipeline_.dispatch(cmd, {&map.surfels(), &map.viewPoseBuffer(), &view.keys, &view.rays, &map.blockBounds()},
                     p, gpu::ComputePipeline::groups(map.size(), SUMA_WG_1D));
}

ModelResolvePass::ModelResolvePass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/model_resolve", 7, sizeof(RenderParams), gpu::texelBindings(0, 1, 2, 6)) {}

void ModelResolvePass::record(gpu::CommandBuffer& cmd, const SurfelMap& map, const RenderRequest& req,
                              ModelView& view) const {
  const RenderParams p = params(map, req, view.geometry());
  pipeline_.dispatch(cmd,
                     {&map.surfels(), &map.viewPoseBuffer(), &view.keys, &view.vertices, &view.normals,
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
