#include <filesystem>

#include "sources.hpp"
#include "suma/core/errors.hpp"

namespace suma::io {

namespace fs = std::filesystem;

std::unique_ptr<ScanSource> openSource(const std::string& path, const SourceOptions& options) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) {
    const std::string name = p.filename().string();
    if (name.find(".rawlog") != std::string::npos) return detail::openRawlog(path, options);
    throw InputError(path, InputError::kNoFrame,
                     "unknown file type: expected an MRPT .rawlog (or a KITTI directory)");
  }
  if (fs::is_directory(p / "velodyne_points", ec)) return detail::openKittiRaw(path, options);
  if (fs::is_directory(p / "velodyne", ec)) return detail::openKittiOdometry(path, options);
  if (!fs::exists(p, ec)) throw InputError(path, InputError::kNoFrame, "no such file or directory");
  throw InputError(path, InputError::kNoFrame,
                   "not a known dataset layout: expected a KITTI odometry sequence (velodyne/, times.txt, "
                   "calib.txt), a KITTI raw drive (velodyne_points/, oxts/) or an MRPT .rawlog file");
}

}  // namespace suma::io
