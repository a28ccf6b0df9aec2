#include "suma/pipeline/map_export.hpp"

#include <fstream>

#include <algorithm>

#include "suma/core/errors.hpp"
#include "suma/core/png.hpp"

namespace suma::pipeline {

std::size_t writeSurfelPly(const std::string& path, const mapping::SurfelMap& map) {
  const auto surfels = map.download();
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("cannot write '" + path + "': check that the directory exists and is writable");
  out << "ply\nformat binary_little_endian 1.0\ncomment suma surfel map, world frame, metres\n"
      << "element vertex " << surfels.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property float radius\nproperty float stability\n"
      << "property uint created_scan\nproperty uint updated_scan\nend_header\n";
  for (const mapping::GpuSurfel& s : surfels) {
    const Eigen::Isometry3d& T = map.pose(s.pose_id);
    const Eigen::Vector3f p = (T * Eigen::Vector3d(s.position.x, s.position.y, s.position.z)).cast<float>();
    const Eigen::Vector3f n = (T.linear() * Eigen::Vector3d(s.normal.x, s.normal.y, s.normal.z)).cast<float>();
    const float rec[8] = {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), s.position.w, s.normal.w};
    out.write(reinterpret_cast<const char*>(rec), sizeof(rec));
    out.write(reinterpret_cast<const char*>(&s.created), 4);
    out.write(reinterpret_cast<const char*>(&s.updated), 4);
  }
  if (!out) throw Error("write error on '" + path + "'");
  return surfels.size();
}

void writeTopViewPng(const std::string& path, const mapping::SurfelMap& map, const Trajectory& trajectory,
                     int max_side) {
  std::vector<Eigen::Vector3d> pts;
  for (const mapping::GpuSurfel& s : map.download()) {
    pts.push_back(map.pose(s.pose_id) * Eigen::Vector3d(s.position.x, s.position.y, s.position.z));
  }
  Eigen::AlignedBox2d box;
  for (const auto& p : pts) box.extend(p.head<2>());
  for (const auto& t : trajectory) box.extend(t.T_world_sensor.translation().head<2>());
  if (box.isEmpty()) throw Error("writeTopViewPng: nothing to draw");
  const double span = std::max(box.sizes().maxCoeff(), 1.0);
  const double px_per_m = (max_side - 20) / span;
  const int w = static_cast<int>(box.sizes().x() * px_per_m) + 20, h = static_cast<int>(box.sizes().y() * px_per_m) + 20;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3, 255);
  auto pixel = [&](const Eigen::Vector2d& p) {
    const int u = 10 + static_cast<int>((p.x() - box.min().x()) * px_per_m);
    const int v = h - 11 - static_cast<int>((p.y() - box.min().y()) * px_per_m);
    return std::pair<int, int>(u, v);
  };
  const double z0 = trajectory.empty() ? 0.0 : trajectory.front().T_world_sensor.translation().z();
  for (const auto& p : pts) {
    const auto [u, v] = pixel(p.head<2>());
    if (u < 0 || v < 0 || u >= w || v >= h) continue;
    // Ground (about 1.7 m below the sensor) light grey, structures darker with height.
    const double rel = std::clamp((p.z() - z0 + 1.7) / 6.0, 0.0, 1.0);
    const auto g = static_cast<std::uint8_t>(200 - 170 * rel);
    std::uint8_t* c = &rgb[(static_cast<std::size_t>(v) * w + u) * 3];
    for (int k = 0; k < 3; ++k) c[k] = std::min(c[k], g);
  }
  for (const auto& t : trajectory) {
    const auto [u, v] = pixel(t.T_world_sensor.translation().head<2>());
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        if (u + du < 0 || v + dv < 0 || u + du >= w || v + dv >= h) continue;
        std::uint8_t* c = &rgb[(static_cast<std::size_t>(v + dv) * w + u + du) * 3];
        c[0] = 220, c[1] = 30, c[2] = 30;
      }
    }
  }
  writePng(path, w, h, 3, rgb);
}

}  // namespace suma::pipeline
