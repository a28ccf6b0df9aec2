#pragma once
// Where `preprocess` and `bench` get scans: a .bin file, a directory of them, a KITTI raw drive
// (velodyne_points/data), a KITTI odometry sequence (velodyne/), or a synthetic scene.
#include <string>
#include <vector>

#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"

namespace suma::cli {

class ScanInput {
 public:
  /// `spec`: a path as above, or "synthetic:courtyard". Throws InputError when nothing is found.
  ScanInput(const std::string& spec, const SensorGeometry& geometry);
  std::size_t size() const { return synthetic_ ? 1 : files_.size(); }
  Scan read(std::size_t i) const;
  std::string describe() const;

 private:
  std::string spec_;
  SensorGeometry geometry_;
  bool synthetic_ = false;
  std::vector<std::string> files_;
};

}  // namespace suma::cli
