#pragma once
#include <string>

#include "suma/core/sensor.hpp"

namespace suma::config {

/// Reads the `sensor:` section of a YAML file over `base` (its `preset` key, when present, replaces
/// the base first). Unknown keys, wrong types and invalid geometry throw ConfigError naming the file.
SensorGeometry loadSensorYaml(const std::string& path, const SensorGeometry& base = {});

/// Resolves a `--sensor` argument: a preset name, or a path to a YAML file.
SensorGeometry resolveSensor(const std::string& name_or_path);

/// Directory of the shipped sensor files (modules/config/sensors).
std::string shippedSensorDir();

}  // namespace suma::config
