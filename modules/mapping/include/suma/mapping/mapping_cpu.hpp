#pragma once
// CPU reference of the model rendering (shaders/mapping/render.comp + model_resolve.comp), the same
// float arithmetic, for tests and debugging.
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/range_image.hpp"
#include "suma/core/sensor.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/mapping/surfel_map.hpp"

namespace suma::mapping {

/// Renders `surfels` (all slots; dead ones are skipped) with poses T_world_scan per pose id.
RangeImage renderCpu(const std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                     const RenderRequest& req, const SensorGeometry& geometry, std::uint32_t max_splat_px);

}  // namespace suma::mapping
