#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "suma/config/pipeline_yaml.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"

namespace suma::config {

namespace {
std::string writeYaml(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "suma_test_config";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

void expectConfigError(const std::string& path, const std::string& needle) {
  try {
    loadSensorYaml(path);
    FAIL() << "expected ConfigError for " << path;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}
}  // namespace

TEST(SensorYaml, EveryShippedFileEqualsItsPreset) {
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(shippedSensorDir())) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    const SensorGeometry y = loadSensorYaml(e.path().string());
    const SensorGeometry p = SensorGeometry::preset(e.path().stem().string());
    EXPECT_EQ(y.name, p.name);
    EXPECT_EQ(y.width, p.width) << e.path();
    EXPECT_EQ(y.height, p.height) << e.path();
    EXPECT_DOUBLE_EQ(y.fov_up_deg, p.fov_up_deg) << e.path();
    EXPECT_DOUBLE_EQ(y.fov_down_deg, p.fov_down_deg) << e.path();
    EXPECT_DOUBLE_EQ(y.min_range_m, p.min_range_m) << e.path();
    EXPECT_DOUBLE_EQ(y.max_range_m, p.max_range_m) << e.path();
  }
  EXPECT_EQ(files, static_cast<int>(SensorGeometry::presetNames().size()));
}

TEST(SensorYaml, OverlaysOnlyTheGivenKeys) {
  const auto path = writeYaml("overlay.yaml", "sensor:\n  preset: os1_64\n  max_range_m: 50\n");
  const SensorGeometry g = loadSensorYaml(path);
  EXPECT_EQ(g.width, 1024);
  EXPECT_DOUBLE_EQ(g.max_range_m, 50.0);
  EXPECT_DOUBLE_EQ(g.fov_up_deg, SensorGeometry::preset("os1_64").fov_up_deg);
}

TEST(SensorYaml, ResolveAcceptsPresetOrPath) {
  EXPECT_EQ(resolveSensor("vlp16").height, 16);
  const auto path = writeYaml("res.yaml", "sensor:\n  height: 32\n");
  EXPECT_EQ(resolveSensor(path).height, 32);
  EXPECT_THROW(resolveSensor("no_such_sensor"), ConfigError);
}

TEST(SensorYaml, UnknownKeyIsAnErrorWithItsLine) {
  expectConfigError(writeYaml("typo.yaml", "sensor:\n  width: 900\n  fov_upp_deg: 3\n"), "fov_upp_deg");
  expectConfigError(writeYaml("typo.yaml", "sensor:\n  width: 900\n  fov_upp_deg: 3\n"), "line 3");
  expectConfigError(writeYaml("top.yaml", "sensors:\n  width: 900\n"), "sensors");
}

TEST(SensorYaml, WrongTypeAndInvalidGeometryAreErrors) {
  expectConfigError(writeYaml("type.yaml", "sensor:\n  width: wide\n"), "sensor.width");
  expectConfigError(writeYaml("geom.yaml", "sensor:\n  fov_up_deg: -30\n"), "fov_up_deg");
  expectConfigError(writeYaml("syntax.yaml", "sensor: [1, 2\n"), "syntax");
  expectConfigError((std::filesystem::temp_directory_path() / "suma_missing.yaml").string(), "cannot open");
}

TEST(PipelineYaml, OverlaysEverySectionIncludingLoops) {
  const auto path = writeYaml("pipeline.yaml",
                              "map:\n  capacity: 123456\nodometry:\n  huber_k: 0.25\n"
                              "loops:\n  enabled: false\n  search_radius_m: 30\n  verify_scans: 7\n");
  pipeline::PipelineConfig c;
  loadPipelineYaml(path, c);
  EXPECT_EQ(c.map.capacity, 123456u);
  EXPECT_DOUBLE_EQ(c.odometry.huber_k, 0.25);
  EXPECT_FALSE(c.loops.enabled);
  EXPECT_DOUBLE_EQ(c.loops.search_radius_m, 30.0);
  EXPECT_EQ(c.loops.verify_scans, 7u);
  EXPECT_DOUBLE_EQ(c.loops.min_travel_m, pipeline::PipelineConfig{}.loops.min_travel_m)
      << "untouched keys keep defaults";
}

TEST(PipelineYaml, SensorAndOtherSectionsInOneFile) {
  // docs/configuration.md shows one overlay with every section; a sensor section beside the others
  // was once rejected ("unknown top-level key 'map'").
  const auto path = writeYaml(
      "all_sections.yaml", "sensor:\n  height: 128\nmap:\n  capacity: 2750000\nodometry:\n  huber_k: 0.3\n");
  pipeline::PipelineConfig c;
  loadPipelineYaml(path, c);
  EXPECT_EQ(c.sensor.height, 128);
  EXPECT_EQ(c.sensor.width, pipeline::PipelineConfig{}.sensor.width) << "untouched sensor keys keep defaults";
  EXPECT_EQ(c.map.capacity, 2750000u);
  EXPECT_DOUBLE_EQ(c.odometry.huber_k, 0.3);
  // A sensor file on its own still holds nothing but the sensor section.
  expectConfigError(path, "unknown top-level key 'map'");
  // Errors inside the section name the overlay file and the line.
  const auto bad = writeYaml("bad_sensor_section.yaml", "map:\n  capacity: 10\nsensor:\n  hieght: 64\n");
  try {
    loadPipelineYaml(bad, c);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sensor.hieght"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
  }
}

TEST(PipelineYaml, UnknownLoopKeyNamesItsLine) {
  const auto path = writeYaml("bad_loops.yaml", "loops:\n  enabled: true\n  radius: 30\n");
  pipeline::PipelineConfig c;
  try {
    loadPipelineYaml(path, c);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("loops.radius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(PipelineYaml, DeskewIsOffOnOrAuto) {
  using D = odometry::OdometryConfig::Deskew;
  EXPECT_EQ(pipeline::PipelineConfig{}.odometry.deskew, D::Auto);
  const std::pair<const char*, D> cases[] = {
      {"auto", D::Auto}, {"on", D::On}, {"off", D::Off}, {"true", D::On}, {"false", D::Off}};
  for (const auto& [text, want] : cases) {
    pipeline::PipelineConfig c;
    loadPipelineYaml(writeYaml("deskew.yaml", std::string("odometry:\n  deskew: ") + text + "\n"), c);
    EXPECT_EQ(c.odometry.deskew, want) << text;
  }
  const auto bad = writeYaml("bad_deskew.yaml", "odometry:\n  huber_k: 0.3\n  deskew: sometimes\n");
  pipeline::PipelineConfig c;
  try {
    loadPipelineYaml(bad, c);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'sometimes'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

}  // namespace suma::config
