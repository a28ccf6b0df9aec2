#pragma once
// CPU reference of paper step 2, the same arithmetic as shaders/preprocess/*.comp (float). For tests
// and debugging; the product runs the GPU passes.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "suma/core/range_image.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"

namespace suma::preprocess {

struct PixelHit {
  int u, v;
  float range_m;
};

/// Pixel of a point (shaders/include/suma/shaders/projection.glsl); nullopt outside range or FOV.
std::optional<PixelHit> projectPoint(const Eigen::Vector3f& p, const SensorGeometry& g);

/// Vertex and index maps: nearest point per pixel, ties to the lower index.
void projectCpu(const Scan& scan, const SensorGeometry& g, RangeImage& out);

/// Normal map from the vertex map (cross(down - v, right - v), horizontal wrap).
void normalsCpu(RangeImage& img);

/// Both steps.
RangeImage preprocessCpu(const Scan& scan, const SensorGeometry& g);

}  // namespace suma::preprocess
