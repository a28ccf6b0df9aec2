#include "suma/gpu/layouts.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/units.hpp"

namespace suma::gpu {

shaders::glsl::ImageGeometry toGpu(const SensorGeometry& g) {
  shaders::glsl::ImageGeometry out{};
  out.width = static_cast<std::uint32_t>(g.width);
  out.height = static_cast<std::uint32_t>(g.height);
  out.fov_up_rad = static_cast<float>(deg2rad(g.fov_up_deg));
  out.fov_rad = static_cast<float>(deg2rad(g.fovDeg()));
  out.min_range_m = static_cast<float>(g.min_range_m);
  out.max_range_m = static_cast<float>(g.max_range_m);
  return out;
}

shaders::glsl::mat4 toGpu(const Eigen::Isometry3d& T) {
  shaders::glsl::mat4 m{};
  const Eigen::Matrix4f f = T.matrix().cast<float>();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) m.m[c * 4 + r] = f(r, c);
  }
  return m;
}

std::optional<PixelHit> projectPoint(const Eigen::Vector3f& p, const SensorGeometry& geometry) {
  const shaders::glsl::ImageGeometry g = toGpu(geometry);  // the shader's float parameters
  constexpr float kPi = 3.14159265358979323846f;
  const float range = std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z());
  if (!(range >= g.min_range_m && range <= g.max_range_m)) return std::nullopt;
  const float yaw = std::atan2(p.y(), p.x());
  const float pitch = std::asin(std::fmax(-1.0f, std::fmin(1.0f, p.z() / range)));
  const float u = 0.5f * (1.0f - yaw / kPi) * static_cast<float>(g.width);
  const float v = (g.fov_up_rad - pitch) / g.fov_rad * static_cast<float>(g.height);
  if (!(v >= 0.0f && v < static_cast<float>(g.height))) return std::nullopt;
  const int w = static_cast<int>(g.width), h = static_cast<int>(g.height);
  const int iu = std::min(std::max(static_cast<int>(std::floor(u)), 0), w - 1);
  const int iv = std::min(std::max(static_cast<int>(std::floor(v)), 0), h - 1);
  return PixelHit{iu, iv, range};
}

}  // namespace suma::gpu
