#pragma once
// CPU reference of paper step 2, the same arithmetic as shaders/preprocess/*.comp (float). For tests
// and debugging; the product runs the GPU passes.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "suma/core/range_image.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

/// The deskewed point measured t seconds after the scan's time (same float formula as sumaDeskew in
/// projection.glsl; t is read in Deskew::Mode::Times only).
Eigen::Vector3f deskewPoint(const Eigen::Vector3f& p, float t, const Deskew& d);

/// Vertex and index maps: nearest point per pixel, ties to the lower index.
void projectCpu(const Scan& scan, const SensorGeometry& g, RangeImage& out, const Deskew& deskew = {});

/// Normal map from the vertex map (cross(v - up, right - left), horizontal wrap, one-sided where a
/// horizontal neighbour is empty; the same rule as normal_map.comp, docs/decisions.md 38).
void normalsCpu(RangeImage& img);

/// Both steps.
RangeImage preprocessCpu(const Scan& scan, const SensorGeometry& g, const Deskew& deskew = {});

}  // namespace suma::preprocess
