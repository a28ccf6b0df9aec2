#include "suma/io/kitti_bin.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace suma::io {

namespace fs = std::filesystem;

Scan readKittiBin(const std::string& path, std::int64_t frame) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path, frame, "cannot open scan file");
  const std::streamoff bytes = in.tellg();
  if (bytes < 0) throw InputError(path, frame, "cannot read scan file size");
  if (bytes % static_cast<std::streamoff>(sizeof(Point)) != 0) {
    throw InputError(path, frame,
                     "size " + std::to_string(bytes) +
                         " bytes is not a multiple of 16 (x, y, z, reflectance float32): truncated file?");
  }
  Scan scan;
  scan.points.resize(static_cast<std::size_t>(bytes) / sizeof(Point));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(scan.points.data()), bytes);
  if (!in) throw InputError(path, frame, "read error");
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point& p = scan.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.intensity)) {
      throw InputError(path, frame, "point " + std::to_string(i) + " has a NaN or infinite value");
    }
  }
  return scan;
}

void writeKittiBin(const std::string& path, const Scan& scan) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(scan.points.data()),
            static_cast<std::streamsize>(scan.points.size() * sizeof(Point)));
  if (!out) throw InputError(path, InputError::kNoFrame, "cannot write scan file");
}

std::vector<std::string> listKittiBins(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, InputError::kNoFrame, "not a directory");
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".bin") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace suma::io
