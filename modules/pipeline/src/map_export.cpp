#include "suma/pipeline/map_export.hpp"

#include <fstream>

#include "suma/core/errors.hpp"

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

}  // namespace suma::pipeline
