#include "suma/config/pipeline_yaml.hpp"

#include <functional>
#include <map>

#include <yaml-cpp/yaml.h>

#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "yaml_file.hpp"

namespace suma::config {

namespace {

using Setter = std::function<void(const YAML::Node&)>;

template <typename T>
Setter field(T& target) {
  return [&target](const YAML::Node& n) { target = n.as<T>(); };
}

void overlaySection(const YAML::Node& section, const std::string& name,
                    const std::map<std::string, Setter>& fields, const std::string& path) {
  if (!section.IsMap()) throw ConfigError(path + ": '" + name + "' must be a mapping");
  for (const auto& kv : section) {
    const auto key = kv.first.as<std::string>();
    const auto it = fields.find(key);
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.first;
      throw ConfigError(path + ": unknown key '" + name + "." + key + "' (line " +
                        std::to_string(kv.first.Mark().line + 1) + "; known: " + known + ")");
    }
    try {
      it->second(kv.second);
    } catch (const YAML::Exception&) {
      throw ConfigError(path + ": " + name + "." + key + " has the wrong type (line " +
                        std::to_string(kv.second.Mark().line + 1) + ")");
    }
  }
}

/// odometry.deskew: off / on / auto (YAML's false and true are off and on).
Setter deskewField(odometry::OdometryConfig::Deskew& target, const std::string& path) {
  return [&target, path](const YAML::Node& n) {
    using D = odometry::OdometryConfig::Deskew;
    const auto v = n.as<std::string>();
    if (v == "off" || v == "false") {
      target = D::Off;
    } else if (v == "on" || v == "true") {
      target = D::On;
    } else if (v == "auto") {
      target = D::Auto;
    } else {
      throw ConfigError(path + ": odometry.deskew is off, on or auto, not '" + v + "' (line " +
                        std::to_string(n.Mark().line + 1) + ")");
    }
  };
}

}  // namespace

static void loadPipelineYamlUnchecked(const std::string& path, pipeline::PipelineConfig& c);

void loadPipelineYaml(const std::string& path, pipeline::PipelineConfig& c) {
  try {
    loadPipelineYamlUnchecked(path, c);
  } catch (const YAML::Exception& e) {
    // What the named checks do not cover (a key that is a sequence, a preset that is a mapping, ...):
    // still a ConfigError naming the file, with yaml-cpp's line and column (found by tests/fuzz).
    throw ConfigError(path + ": " + e.what());
  }
}

static void loadPipelineYamlUnchecked(const std::string& path, pipeline::PipelineConfig& c) {
  const YAML::Node root = detail::loadYamlFile(path);
  if (root.IsNull()) return;
  if (!root.IsMap()) throw ConfigError(path + ": expected a YAML mapping at the top level");
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (key != "sensor" && key != "map" && key != "odometry" && key != "loops") {
      throw ConfigError(path + ": unknown top-level key '" + key + "' (known: sensor, map, odometry, loops)");
    }
  }
  c.sensor = detail::overlaySensorSection(root["sensor"], path, c.sensor);
  auto& m = c.map;
  if (root["map"]) {
    overlaySection(root["map"], "map",
                   {{"capacity", field(m.capacity)},
                    {"active_window_scans", field(m.active_window_scans)},
                    {"max_splat_px", field(m.max_splat_px)},
                    {"model_max_range_m", field(m.model_max_range_m)},
                    {"max_distance_m", field(m.max_distance_m)},
                    {"max_normal_angle_deg", field(m.max_normal_angle_deg)},
                    {"p_stable", field(m.p_stable)},
                    {"sigma_angle_rad", field(m.sigma_angle_rad)},
                    {"sigma_distance_m", field(m.sigma_distance_m)},
                    {"stability_max", field(m.stability_max)},
                    {"stability_stable", field(m.stability_stable)},
                    {"stability_remove", field(m.stability_remove)},
                    {"stability_penalty", field(m.stability_penalty)},
                    {"unstable_max_age", field(m.unstable_max_age)},
                    {"min_radius_m", field(m.min_radius_m)},
                    {"max_radius_m", field(m.max_radius_m)},
                    {"compact_every", field(m.compact_every)},
                    {"track_stable_only", field(m.track_stable_only)},
                    {"bootstrap_scans", field(m.bootstrap_scans)},
                    {"active_area_radius_m", field(m.active_area_radius_m)},
                    {"offload_hysteresis_m", field(m.offload_hysteresis_m)},
                    {"offload_every_scans", field(m.offload_every_scans)},
                    {"host_memory_mib", field(m.host_memory_mib)}},
                   path);
  }
  auto& o = c.odometry;
  if (root["odometry"]) {
    overlaySection(root["odometry"], "odometry",
                   {{"max_iterations", field(o.max_iterations)},
                    {"convergence", field(o.convergence)},
                    {"max_distance_m", field(o.max_distance_m)},
                    {"max_normal_angle_deg", field(o.max_normal_angle_deg)},
                    {"huber_k", field(o.huber_k)},
                    {"fallback_translation_m", field(o.fallback_translation_m)},
                    {"fallback_rotation_rad", field(o.fallback_rotation_rad)},
                    {"min_inlier_ratio", field(o.min_inlier_ratio)},
                    {"weak_inlier_ratio", field(o.weak_inlier_ratio)},
                    {"degenerate_ratio", field(o.degenerate_ratio)},
                    {"deskew", deskewField(o.deskew, path)}},
                   path);
  }
  auto& l = c.loops;
  if (root["loops"]) {
    overlaySection(root["loops"], "loops",
                   {{"enabled", field(l.enabled)},
                    {"search_radius_m", field(l.search_radius_m)},
                    {"min_age_scans", field(l.min_age_scans)},
                    {"min_travel_m", field(l.min_travel_m)},
                    {"search_every_scans", field(l.search_every_scans)},
                    {"old_view_window_scans", field(l.old_view_window_scans)},
                    {"max_icp_iterations", field(l.max_icp_iterations)},
                    {"min_inlier_ratio", field(l.min_inlier_ratio)},
                    {"max_rms_m", field(l.max_rms_m)},
                    {"drift_min_m", field(l.drift_min_m)},
                    {"drift_fraction", field(l.drift_fraction)},
                    {"max_correction_deg", field(l.max_correction_deg)},
                    {"max_residual_ratio", field(l.max_residual_ratio)},
                    {"min_valid_ratio", field(l.min_valid_ratio)},
                    {"max_outlier_ratio", field(l.max_outlier_ratio)},
                    {"outlier_fraction_floor", field(l.outlier_fraction_floor)},
                    {"verify_scans", field(l.verify_scans)},
                    {"verify_translation_m", field(l.verify_translation_m)},
                    {"verify_rotation_deg", field(l.verify_rotation_deg)},
                    {"cooldown_scans", field(l.cooldown_scans)}},
                   path);
  }
}

}  // namespace suma::config
