// map.ply (map frame) -> map_enu.ply (the local ENU frame at the georeference's origin), streamed.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "suma/core/version.hpp"
#include "suma/geo/georef_io.hpp"
#include "surfel_ply.hpp"

namespace suma::geo {

std::size_t writeEnuPlyFromPly(const std::string& ply_path, const std::string& out_path,
                               const Georeferencer& geo, const std::vector<Eigen::Isometry3d>& corrections) {
  const Georeference& g = geo.georeference();
  std::size_t count = 0;
  {
    std::ifstream probe;
    count = detail::openPly(probe, ply_path);
  }
  // Written beside the target and renamed when complete: a failed export leaves no PLY that looks whole.
  const std::string tmp = out_path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out)
      throw InputError(out_path, InputError::kNoFrame, "cannot write (check the directory and permissions)");
    char origin[200];
    std::snprintf(origin, sizeof origin,
                  "comment origin WGS84 latitude_deg %.10f longitude_deg %.10f ellipsoidal_height_m %.4f\n",
                  g.origin.latitude_deg, g.origin.longitude_deg, g.origin.altitude_m);
    out << "ply\nformat binary_little_endian 1.0\n"
        << "comment suma " << version()
        << " surfel map in the local ENU frame at the origin (x east, y north, z up; metres)\n"
        << origin << "comment the same points in UTM: map.las (EPSG:" << g.epsg << ")\n"
        << "element vertex " << count << "\n";
    for (const char* p : detail::kPlyLayout) out << "property " << p << "\n";
    out << "end_header\n";
    const Eigen::Matrix3d R = g.T_enu_map.linear();
    std::vector<detail::PlySurfel> buf;
    std::size_t done = 0;
    detail::forEachChunk(ply_path, [&](const detail::PlySurfel* s, std::size_t n) {
      buf.assign(s, s + n);
      for (detail::PlySurfel& r : buf) {
        Eigen::Vector3d p, nrm;
        detail::correctedSurfel(r, corrections, p, nrm);
        const Eigen::Vector3f e = geo.toEnu(p).cast<float>();
        const Eigen::Vector3f ne = (R * nrm).cast<float>();
        r.x = e.x(), r.y = e.y(), r.z = e.z();
        r.nx = ne.x(), r.ny = ne.y(), r.nz = ne.z();
      }
      out.write(reinterpret_cast<const char*>(buf.data()),
                static_cast<std::streamsize>(n * sizeof(detail::PlySurfel)));
      done += n;
    });
    out.flush();
    if (!out || done != count) throw InputError(out_path, InputError::kNoFrame, "write error");
  }
  std::filesystem::rename(tmp, out_path);
  return count;
}

}  // namespace suma::geo
