#include "suma/mapping/update_passes.hpp"

#include <algorithm>
#include <cmath>

#include "suma/gpu/commands.hpp"

namespace suma::mapping {

using shaders::glsl::MapConstants;
using shaders::glsl::ScanParams;

MapConstants mapConstants(const MapConfig& c, const SensorGeometry& g) {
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

namespace {
std::uint32_t pixelCount(const UpdateParams& p) { return p.image.width * p.image.height; }
std::uint32_t pixelGroups(const UpdateParams& p) {
  return gpu::ComputePipeline::groups(pixelCount(p), SUMA_WG_1D);
}
}  // namespace

UpdateBuffers::UpdateBuffers(const gpu::Context& ctx, std::size_t pixels, std::uint32_t capacity)
    : claims(ctx, VkDeviceSize(capacity) * 8, gpu::MemoryUsage::DeviceLocal, "surfel claims"),
      assoc(ctx, pixels * 4, gpu::MemoryUsage::DeviceLocal, "association"),
      group_counts(ctx, (std::max<std::size_t>(pixels, capacity) / SUMA_WG_1D + 2) * 4,
                   gpu::MemoryUsage::DeviceLocal, "group counts"),
      offsets(ctx, (std::max<std::size_t>(pixels, capacity) / SUMA_WG_1D + 2) * 4,
              gpu::MemoryUsage::HostReadback, "group offsets"),
      constants(ctx, sizeof(MapConstants), gpu::MemoryUsage::HostUpload, "map constants"),
      first_dead(ctx, 4, gpu::MemoryUsage::HostReadback, "first removed slot") {}

AssociatePass::AssociatePass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/associate", 9, sizeof(UpdateParams), gpu::texelBindings(0, 1, 2, 4, 7, 8)) {}

void AssociatePass::record(gpu::CommandBuffer& cmd, const UpdateParams& p, const gpu::Buffer& data_vertices,
                           const gpu::Buffer& data_normals, const gpu::Buffer& model_indices,
                           const gpu::Buffer& model_vertices, const gpu::Buffer& model_normals,
                           gpu::Buffer& surfels, UpdateBuffers& work) const {
  cmd.fill(work.claims, 0xFFFFFFFFu, 0, VkDeviceSize(p.num_surfels) * 8);
  cmd.barrier();
  pipeline_.dispatch(cmd,
                     {&data_vertices, &data_normals, &model_indices, &surfels, &model_vertices, &work.claims,
                      &work.assoc, &work.constants, &model_normals},
                     p, pixelGroups(p));
}

SurfelUpdatePass::SurfelUpdatePass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/update", 10, sizeof(UpdateParams), gpu::texelBindings(0, 1, 2, 3, 5, 6, 8, 9)) {
}

void SurfelUpdatePass::record(gpu::CommandBuffer& cmd, const UpdateParams& p,
                              const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
                              gpu::Buffer& surfels, const gpu::Buffer& poses, gpu::Buffer& block_bounds,
                              UpdateBuffers& work) const {
  pipeline_.dispatch(cmd,
                     {&data_vertices, &data_normals, &work.assoc, &work.claims, &surfels, &poses,
                      &work.constants, &block_bounds, &surfels, &block_bounds},
                     p, pixelGroups(p));
}

SurfelCreatePass::SurfelCreatePass(const gpu::Context& ctx)
    : count_(ctx, "mapping/create_count", 2, sizeof(ScanParams), gpu::texelBindings(0)),
      scan_(ctx),
      write_(ctx, "mapping/create_write", 8, sizeof(UpdateParams), gpu::texelBindings(0, 1, 2, 3, 5)) {}

void SurfelCreatePass::record(gpu::CommandBuffer& cmd, const UpdateParams& p,
                              const gpu::Buffer& data_vertices, const gpu::Buffer& data_normals,
                              gpu::Buffer& surfels, gpu::Buffer& block_bounds, gpu::Buffer& block_oldest,
                              UpdateBuffers& work) const {
  const std::uint32_t groups = pixelGroups(p);
  const ScanParams sp{pixelCount(p), groups, p.num_surfels, 0};
  count_.dispatch(cmd, {&work.assoc, &work.group_counts}, sp, groups);
  cmd.barrier();
  scan_.record(cmd, work.group_counts, work.offsets, sp.num_items, groups, p.num_surfels);
  cmd.barrier();
  write_.dispatch(cmd,
                  {&work.assoc, &work.offsets, &data_vertices, &data_normals, &surfels, &work.constants,
                   &block_bounds, &block_oldest},
                  p, groups);
}

std::uint32_t SurfelCreatePass::newCount(const UpdateBuffers& work, std::uint32_t pixels) {
  std::uint32_t total = 0;
  const std::uint32_t groups = gpu::ComputePipeline::groups(pixels, SUMA_WG_1D);
  work.offsets.download(&total, 4, VkDeviceSize(groups) * 4);
  return total;
}

MaintainPass::MaintainPass(const gpu::Context& ctx)
    : pipeline_(ctx, "mapping/maintain", 5, sizeof(UpdateParams), gpu::texelBindings(1, 2, 3)),
      blocks_(ctx, "maintain block list") {}

void MaintainPass::record(gpu::CommandBuffer& cmd, const UpdateParams& p, gpu::Buffer& surfels,
                          const std::vector<std::uint32_t>& bounds, const UpdateBuffers& work) {
  // Blocks with surfels that may change: updated since skip_below, or before evict_before.
  blocks_.set(
      selectBlocks(bounds, [&p](std::uint32_t b) { return b < p.evict_before || b >= p.skip_below; }));
  if (blocks_.size() == 0) return;
  pipeline_.dispatch(cmd, {&surfels, &work.constants, &blocks_.buffer(), &surfels, &work.first_dead}, p,
                     blocks_.size());
}

}  // namespace suma::mapping
