#include "suma/config/sensor_yaml.hpp"

#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "suma/core/errors.hpp"
#include "yaml_file.hpp"

namespace suma::config {

namespace {

template <typename T>
void overlay(const YAML::Node& node, const char* key, T& value, const std::string& path) {
  if (!node[key]) return;
  try {
    value = node[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(path + ": sensor." + key + " has the wrong type (line " +
                      std::to_string(node[key].Mark().line + 1) + ")");
  }
}

}  // namespace

SensorGeometry loadSensorYaml(const std::string& path, const SensorGeometry& base) {
  try {
    const YAML::Node root = detail::loadYamlFile(path);
    if (!root.IsMap()) throw ConfigError(path + ": expected a YAML mapping at the top level");
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      if (key != "sensor") throw ConfigError(path + ": unknown top-level key '" + key + "'");
    }
    return detail::overlaySensorSection(root["sensor"], path, base);
  } catch (const YAML::Exception& e) {  // a key that is no name, a preset that is a mapping, ...
    throw ConfigError(path + ": " + e.what());
  }
}

SensorGeometry detail::overlaySensorSection(const YAML::Node& s, const std::string& path,
                                            const SensorGeometry& base) {
  SensorGeometry g = base;
  if (!s) return g;
  if (!s.IsMap()) throw ConfigError(path + ": 'sensor' must be a mapping");
  static const std::set<std::string> kKeys = {"preset",     "name",         "width",       "height",
                                              "fov_up_deg", "fov_down_deg", "min_range_m", "max_range_m"};
  for (const auto& kv : s) {
    const auto key = kv.first.as<std::string>();
    if (!kKeys.count(key)) {
      throw ConfigError(path + ": unknown key 'sensor." + key + "' (line " +
                        std::to_string(kv.first.Mark().line + 1) + ")");
    }
  }
  if (s["preset"]) g = SensorGeometry::preset(s["preset"].as<std::string>());
  overlay(s, "name", g.name, path);
  overlay(s, "width", g.width, path);
  overlay(s, "height", g.height, path);
  overlay(s, "fov_up_deg", g.fov_up_deg, path);
  overlay(s, "fov_down_deg", g.fov_down_deg, path);
  overlay(s, "min_range_m", g.min_range_m, path);
  overlay(s, "max_range_m", g.max_range_m, path);
  try {
    g.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  return g;
}

SensorGeometry resolveSensor(const std::string& name_or_path) {
  const bool yaml_suffix =
      name_or_path.size() > 5 && name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0;
  if (yaml_suffix || name_or_path.find('/') != std::string::npos) {
    return loadSensorYaml(name_or_path);
  }
  return SensorGeometry::preset(name_or_path);
}

std::string shippedSensorDir() { return SUMA_SENSOR_CONFIG_DIR; }

}  // namespace suma::config
