#pragma once
// Loading a YAML file with the project's errors (internal to config).
#include <string>

#include <yaml-cpp/yaml.h>

#include "suma/core/errors.hpp"
#include "suma/core/sensor.hpp"

namespace suma::config::detail {

/// The file's root node; throws ConfigError naming the file for a missing file or a syntax error.
inline YAML::Node loadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open configuration file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
}

/// The `sensor:` section `s` (may be undefined: `base` unchanged) over `base`; errors name `path`.
/// Shared by sensor files (nothing but `sensor:`) and --config overlays (every section).
SensorGeometry overlaySensorSection(const YAML::Node& s, const std::string& path, const SensorGeometry& base);

}  // namespace suma::config::detail
