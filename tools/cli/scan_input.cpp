#include "scan_input.hpp"

#include <filesystem>

#include "suma/core/errors.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::cli {

namespace fs = std::filesystem;

ScanInput::ScanInput(const std::string& spec, const SensorGeometry& geometry)
    : spec_(spec), geometry_(geometry) {
  if (spec == "synthetic:courtyard") {
    synthetic_ = true;
    return;
  }
  if (spec.rfind("synthetic:", 0) == 0) {
    throw InputError(spec, InputError::kNoFrame, "unknown synthetic scene (known: synthetic:courtyard)");
  }
  std::error_code ec;
  if (fs::is_regular_file(spec, ec)) {
    files_.push_back(spec);
  } else if (fs::is_directory(fs::path(spec) / "velodyne_points" / "data", ec)) {
    files_ = io::listKittiBins((fs::path(spec) / "velodyne_points" / "data").string());
  } else if (fs::is_directory(fs::path(spec) / "velodyne", ec)) {
    files_ = io::listKittiBins((fs::path(spec) / "velodyne").string());
  } else if (fs::is_directory(spec, ec)) {
    files_ = io::listKittiBins(spec);
  } else {
    throw InputError(spec, InputError::kNoFrame, "no such file or directory");
  }
  if (files_.empty()) throw InputError(spec, InputError::kNoFrame, "no .bin scans found");
}

Scan ScanInput::read(std::size_t i) const {
  if (synthetic_) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, 1.73);  // KITTI's velodyne height
    return sim::AnalyticScene::courtyard().renderPixelCentres(geometry_, T, 120.0);
  }
  return io::readKittiBin(files_.at(i), static_cast<std::int64_t>(i));
}

std::string ScanInput::describe() const {
  return synthetic_ ? "synthetic courtyard (" + geometry_.name + ")"
                    : spec_ + " (" + std::to_string(files_.size()) + " scans)";
}

}  // namespace suma::cli
