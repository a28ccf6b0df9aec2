#include "suma/mapping/mapping_cpu.hpp"

#include <cmath>
#include <cstring>

#include "suma/preprocess/gpu_geometry.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"

namespace suma::mapping {

namespace {

Eigen::Matrix4f gpuMatrix(const Eigen::Isometry3d& T) {
  const auto m = preprocess::toGpu(T);
  Eigen::Matrix4f out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out(r, c) = m.m[c * 4 + r];
  }
  return out;
}

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

bool drawn(const GpuSurfel& s, const RenderRequest& req) {
  if (!(s.flags & SUMA_SURFEL_ALIVE) || s.normal.w < req.min_stability) return false;
  if (req.mode == RenderMode::All) return true;
  const bool recent = s.updated >= req.active_since;
  return (req.mode == RenderMode::Active) == recent;
}

}  // namespace

RangeImage renderCpu(const std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                     const RenderRequest& req, const SensorGeometry& geometry, std::uint32_t max_splat_px) {
  const auto g = preprocess::toGpu(geometry);
  const int W = static_cast<int>(g.width), H = static_cast<int>(g.height);
  std::vector<std::uint64_t> keys(static_cast<std::size_t>(W) * H, ~0ull);
  const Eigen::Isometry3d T_view_world = req.T_world_view.inverse();
  std::vector<Eigen::Matrix4f> T_view_pose(poses.size());  // as SurfelMap::setView: double, then float
  for (std::size_t i = 0; i < poses.size(); ++i) T_view_pose[i] = gpuMatrix(T_view_world * poses[i]);

  auto surfelInView = [&](const GpuSurfel& s, Eigen::Vector3f& c, Eigen::Vector3f& n) {
    const Eigen::Matrix4f& T = T_view_pose.at(s.pose_id);
    c = (T * Eigen::Vector4f(s.position.x, s.position.y, s.position.z, 1.0f)).head<3>();
    n = T.topLeftCorner<3, 3>() * Eigen::Vector3f(s.normal.x, s.normal.y, s.normal.z);
  };

  const std::vector<Eigen::Vector4f> rays = rayTable(geometry);
  for (std::size_t i = 0; i < surfels.size(); ++i) {
    const GpuSurfel& s = surfels[i];
    if (!drawn(s, req)) continue;
    Eigen::Vector3f c, n;
    surfelInView(s, c, n);
    if (n.dot(c) >= 0.0f) continue;
    const auto hit = preprocess::projectPoint(c, geometry);
    if (!hit) continue;
    if (req.points_only) {
      std::uint64_t& k = keys[static_cast<std::size_t>(hit->v) * W + hit->u];
      k = std::min(k, (std::uint64_t(bits(hit->range_m)) << 32) | std::uint64_t(i));
      continue;
    }
    const float radius = s.position.w;
    const float angle = radius / hit->range_m;
    const int hx = std::min(static_cast<int>(std::ceil(angle * static_cast<float>(W) / 6.28318531f)),
                            static_cast<int>(max_splat_px));
    const int hy = std::min(static_cast<int>(std::ceil(angle * static_cast<float>(H) / g.fov_rad)),
                            static_cast<int>(max_splat_px));
    const float nc = n.dot(c);
    for (int dy = -hy; dy <= hy; ++dy) {
      const int v = hit->v + dy;
      if (v < 0 || v >= H) continue;
      for (int dx = -hx; dx <= hx; ++dx) {
        const std::size_t pix = static_cast<std::size_t>(v) * W + static_cast<std::size_t>((hit->u + dx + W) % W);
        const Eigen::Vector3f d = rays[pix].head<3>();
        const float denom = n.dot(d);
        if (denom > -1e-3f) continue;
        const float t = nc / denom;
        if (t <= 0.0f || (t * d - c).norm() > radius) continue;
        keys[pix] = std::min(keys[pix], (std::uint64_t(bits(t)) << 32) | std::uint64_t(i));
      }
    }
  }

  RangeImage img;
  img.resize(W, H);
  for (std::size_t pix = 0; pix < keys.size(); ++pix) {
    if (keys[pix] == ~0ull) continue;
    const auto i = static_cast<std::uint32_t>(keys[pix] & 0xFFFFFFFFull);
    Eigen::Vector3f c, n;
    surfelInView(surfels[i], c, n);
    float t;
    const auto tb = static_cast<std::uint32_t>(keys[pix] >> 32);
    std::memcpy(&t, &tb, 4);
    const Eigen::Vector3f x = req.points_only ? c : Eigen::Vector3f(t * rays[pix].head<3>());
    img.vertices[pix] = Eigen::Vector4f(x.x(), x.y(), x.z(), t);
    img.normals[pix] = Eigen::Vector4f(n.x(), n.y(), n.z(), 1.0f);
    img.indices[pix] = i;
  }
  return img;
}

}  // namespace suma::mapping
