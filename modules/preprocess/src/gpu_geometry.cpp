#include "suma/preprocess/gpu_geometry.hpp"

#include <cmath>

namespace suma::preprocess {

shaders::glsl::ImageGeometry toGpu(const SensorGeometry& g) {
  constexpr double kDeg = M_PI / 180.0;
  shaders::glsl::ImageGeometry out{};
  out.width = static_cast<std::uint32_t>(g.width);
  out.height = static_cast<std::uint32_t>(g.height);
  out.fov_up_rad = static_cast<float>(g.fov_up_deg * kDeg);
  out.fov_rad = static_cast<float>(g.fovDeg() * kDeg);
  out.min_range_m = static_cast<float>(g.min_range_m);
  out.max_range_m = static_cast<float>(g.max_range_m);
  return out;
}

void setDeskew(shaders::glsl::ProjectParams& p, const Deskew& d) {
  p.deskew_v = {static_cast<float>(d.translation_m.x()), static_cast<float>(d.translation_m.y()),
                static_cast<float>(d.translation_m.z()), d.enabled ? 1.0f : 0.0f};
  p.deskew_w = {static_cast<float>(d.rotation_rad.x()), static_cast<float>(d.rotation_rad.y()),
                static_cast<float>(d.rotation_rad.z()), 0.0f};
}

shaders::glsl::mat4 toGpu(const Eigen::Isometry3d& T) {
  shaders::glsl::mat4 m{};
  const Eigen::Matrix4f f = T.matrix().cast<float>();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) m.m[c * 4 + r] = f(r, c);
  }
  return m;
}

}  // namespace suma::preprocess
