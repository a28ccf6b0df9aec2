#include "suma/pipeline/map_export.hpp"

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "suma/core/errors.hpp"
#include "suma/core/png.hpp"

namespace suma::pipeline {

std::size_t writeSurfelPly(const std::string& path, const mapping::SurfelMap& map) {
  // Streamed: the map is visited in runs (GPU chunks, host groups), never copied whole.
  const std::size_t count = map.liveOnGpu() + map.offloaded();
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error("cannot write '" + path + "': check that the directory exists and is writable");
  out << "ply\nformat binary_little_endian 1.0\ncomment suma surfel map, world frame, metres\n"
      << "element vertex " << count << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property float radius\nproperty float stability\n"
      << "property uint created_scan\nproperty uint updated_scan\nend_header\n";
  struct Record {
    float v[8];
    std::uint32_t created, updated;
  };
  static_assert(sizeof(Record) == 40, "PLY vertex record");
  std::vector<Record> records;
  std::size_t written = 0;
  map.forEachLive([&](const mapping::GpuSurfel* surfels, std::size_t n) {
    records.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const mapping::GpuSurfel& s = surfels[k];
      const Eigen::Isometry3d& T = map.pose(s.pose_id);
      const Eigen::Vector3f p = (T * Eigen::Vector3d(s.position.x, s.position.y, s.position.z)).cast<float>();
      const Eigen::Vector3f nv =
          (T.linear() * Eigen::Vector3d(s.normal.x, s.normal.y, s.normal.z)).cast<float>();
      records[k] = Record{
          {p.x(), p.y(), p.z(), nv.x(), nv.y(), nv.z(), s.position.w, s.normal.w}, s.created, s.updated};
    }
    out.write(reinterpret_cast<const char*>(records.data()),
              static_cast<std::streamsize>(n * sizeof(Record)));
    written += n;
  });
  out.close();  // the last buffered block is written here: a full disk shows only now
  if (!out) throw Error("write error on '" + path + "' (disk full or not writable?)");
  if (written != count)
    throw Error("map export: " + std::to_string(written) + " surfels written, header says " +
                std::to_string(count));
  return count;
}

void writeTopViewPng(const std::string& path, const mapping::SurfelMap& map, const Trajectory& trajectory,
                     int max_side) {
  // Two streamed passes over the map: the extent, then the drawing.
  auto world = [&](const mapping::GpuSurfel& s) {
    return map.pose(s.pose_id) * Eigen::Vector3d(s.position.x, s.position.y, s.position.z);
  };
  Eigen::AlignedBox2d box;
  map.forEachLive([&](const mapping::GpuSurfel* surfels, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) box.extend(world(surfels[k]).head<2>());
  });
  for (const auto& t : trajectory) box.extend(t.T_world_sensor.translation().head<2>());
  if (box.isEmpty()) throw Error("writeTopViewPng: nothing to draw");
  const double span = std::max(box.sizes().maxCoeff(), 1.0);
  const double px_per_m = (max_side - 20) / span;
  const int w = static_cast<int>(box.sizes().x() * px_per_m) + 20,
            h = static_cast<int>(box.sizes().y() * px_per_m) + 20;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3, 255);
  auto pixel = [&](const Eigen::Vector2d& p) {
    const int u = 10 + static_cast<int>((p.x() - box.min().x()) * px_per_m);
    const int v = h - 11 - static_cast<int>((p.y() - box.min().y()) * px_per_m);
    return std::pair<int, int>(u, v);
  };
  const double z0 = trajectory.empty() ? 0.0 : trajectory.front().T_world_sensor.translation().z();
  map.forEachLive([&](const mapping::GpuSurfel* surfels, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d p = world(surfels[k]);
      const auto [u, v] = pixel(p.head<2>());
      if (u < 0 || v < 0 || u >= w || v >= h) continue;
      // Ground (about 1.7 m below the sensor) light grey, structures darker with height.
      const double rel = std::clamp((p.z() - z0 + 1.7) / 6.0, 0.0, 1.0);
      const auto g = static_cast<std::uint8_t>(200 - 170 * rel);
      std::uint8_t* c = &rgb[(static_cast<std::size_t>(v) * w + u) * 3];
      for (int j = 0; j < 3; ++j) c[j] = std::min(c[j], g);
    }
  });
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
