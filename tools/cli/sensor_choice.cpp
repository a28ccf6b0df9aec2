#include "sensor_choice.hpp"

#include <iostream>
#include <utility>

#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/sensor_fit.hpp"

namespace suma::cli {

namespace {

std::string chooseHint(const SensorGeometry& g) {
  std::string presets;
  for (const std::string& n : SensorGeometry::presetNames()) presets += (presets.empty() ? "" : ", ") + n;
  return "; the data does not fit sensor '" + g.name + "': choose its sensor with --sensor (" + presets +
         ", or a YAML file: docs/configuration.md)";
}

}  // namespace

SensorGeometry chooseSensor(const Args& args, const io::ScanSource* source, const std::string& who) {
  if (const auto s = args.value("--sensor")) return config::resolveSensor(*s);
  if (source) {
    if (const auto hint = source->sensorHint()) {
      std::cerr << who << ": sensor " << hint->preset << " from the data (" << hint->reason
                << "; --sensor overrides)\n";
      return SensorGeometry::preset(hint->preset);
    }
  }
  return SensorGeometry::preset("kitti_hdl64");
}

SensorFitCheck::SensorFitCheck(SensorGeometry geometry, std::string file)
    : g_(std::move(geometry)), file_(std::move(file)) {}

void SensorFitCheck::before(const Scan& scan, std::int64_t frame) {
  if (checked_points_) return;
  const SensorFit fit = measureSensorFit(scan.points, g_);
  if (fit.in_range < 1000) return;  // too few points to tell: the next scan is checked
  checked_points_ = true;
  if (const auto why = sensorMisfit(fit, g_)) throw InputError(file_, frame, *why + chooseHint(g_));
}

void SensorFitCheck::after(const pipeline::ScanResult& r, std::int64_t frame) {
  if (checked_map_ || !checked_points_ || r.status == pipeline::TrackingStatus::Skipped) return;
  checked_map_ = true;
  if (r.surfels == 0) {
    throw InputError(file_, frame,
                     "the map is empty after the first scan (" +
                         std::to_string(static_cast<long long>(r.valid_pixels)) +
                         " valid pixels, no surfel)" + chooseHint(g_));
  }
}

}  // namespace suma::cli
