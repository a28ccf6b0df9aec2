#pragma once
// suma's surfel PLY (pipeline::writeSurfelPly), read back in chunks: the input of map.las and
// map_enu.ply (streamed, the map can be larger than memory). Private to the geo module.
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/errors.hpp"

namespace suma::geo::detail {

/// The PLY vertex record of pipeline::writeSurfelPly.
struct PlySurfel {
  float x, y, z, nx, ny, nz, radius, stability;
  std::uint32_t created, updated;
};
static_assert(sizeof(PlySurfel) == 40, "PLY vertex record");

inline constexpr const char* kPlyLayout[] = {
    "float x",  "float y",      "float z",         "float nx",          "float ny",
    "float nz", "float radius", "float stability", "uint created_scan", "uint updated_scan"};

/// Opens the PLY, checks that it is suma's surfel layout and returns the vertex count.
inline std::size_t openPly(std::ifstream& in, const std::string& path) {
  in.open(path, std::ios::binary);
  if (!in) throw InputError(path, InputError::kNoFrame, "cannot open the map (PLY)");
  std::string line;
  std::getline(in, line);
  if (line != "ply") throw InputError(path, InputError::kNoFrame, "not a PLY file");
  std::size_t count = 0, property = 0;
  bool binary = false, vertex = false;
  while (std::getline(in, line)) {
    if (line == "end_header") break;
    std::istringstream s(line);
    std::string word;
    s >> word;
    if (word == "format") {
      binary = line == "format binary_little_endian 1.0";
    } else if (word == "element") {
      std::string name;
      s >> name >> count;
      if (name != "vertex" || vertex)
        throw InputError(path, InputError::kNoFrame, "expected one vertex element");
      vertex = true;
    } else if (word == "property") {
      const std::string p = line.substr(9);
      if (property >= std::size(kPlyLayout) || p != kPlyLayout[property]) {
        throw InputError(path, InputError::kNoFrame,
                         "property '" + p +
                             "' is not suma's surfel layout (x y z nx ny nz radius stability "
                             "created_scan updated_scan)");
      }
      ++property;
    }
  }
  if (line != "end_header" || !binary || !vertex || property != std::size(kPlyLayout)) {
    throw InputError(path, InputError::kNoFrame,
                     "not a binary little-endian PLY with suma's surfel layout (written by suma run)");
  }
  return count;
}

/// Reads the vertex records in chunks; fn(records, n).
template <class Fn>
void forEachChunk(const std::string& path, Fn fn) {
  std::ifstream in;
  const std::size_t count = openPly(in, path);
  std::vector<PlySurfel> buf(std::min<std::size_t>(count, 65536));
  std::size_t done = 0;
  while (done < count) {
    const std::size_t n = std::min(buf.size(), count - done);
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(n * sizeof(PlySurfel)));
    if (!in) {
      throw InputError(path, InputError::kNoFrame,
                       "truncated: " + std::to_string(done) + " of " + std::to_string(count) + " surfels");
    }
    fn(buf.data(), n);
    done += n;
  }
}

/// A surfel's position and normal (map frame) moved by its creating scan's correction (`corrections`
/// per scan; empty or too short: unmoved), as the pipeline moves surfels with their scan's pose.
inline void correctedSurfel(const PlySurfel& s, const std::vector<Eigen::Isometry3d>& corrections,
                            Eigen::Vector3d& p, Eigen::Vector3d& n) {
  p = Eigen::Vector3d(s.x, s.y, s.z);
  n = Eigen::Vector3d(s.nx, s.ny, s.nz);
  if (s.created < corrections.size()) {
    p = corrections[s.created] * p;
    n = corrections[s.created].linear() * n;
  }
}

}  // namespace suma::geo::detail
