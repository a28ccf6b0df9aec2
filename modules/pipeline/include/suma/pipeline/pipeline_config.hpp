#pragma once
// Everything `suma run` can be configured with; the defaults are the method's reference values.
#include "suma/core/sensor.hpp"
#include "suma/loop/loop_config.hpp"
#include "suma/mapping/map_config.hpp"
#include "suma/odometry/odometry_config.hpp"

namespace suma::pipeline {

struct PipelineConfig {
  SensorGeometry sensor;
  mapping::MapConfig map;
  odometry::OdometryConfig odometry;
  loop::LoopConfig loops;
};

}  // namespace suma::pipeline
