#pragma once
// Which sensor geometry a run uses, and the check that the data fits it (issue 18: a VLP-16 scan
// run with the HDL-64E preset gave "0 surfels" and exit 0). Shared by suma run and suma odometry.
#include <cstdint>
#include <string>

#include "args.hpp"
#include "suma/core/scan.hpp"
#include "suma/core/sensor.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/pipeline/suma_pipeline.hpp"

namespace suma::cli {

/// --sensor when given; else the preset the data names (source->sensorHint(), said on stderr as
/// "<who>: sensor vlp16 from the data (...)"); else kitti_hdl64. A --config overlay applies after.
SensorGeometry chooseSensor(const Args& args, const io::ScanSource* source, const std::string& who);

/// The first scan against the sensor geometry: before it is processed, its points (most outside the
/// vertical field of view, or most rows empty: sensorMisfit); after it, the map (no surfel at all).
/// Either throws InputError naming `file`, the frame and --sensor.
class SensorFitCheck {
 public:
  SensorFitCheck(SensorGeometry geometry, std::string file);
  void before(const Scan& scan, std::int64_t frame);
  void after(const pipeline::ScanResult& r, std::int64_t frame);

 private:
  SensorGeometry g_;
  std::string file_;
  bool checked_points_ = false, checked_map_ = false;
};

}  // namespace suma::cli
