#pragma once
// YAML overlay of the whole pipeline configuration (`suma run --config FILE`). Sections: sensor,
// map, odometry; each key is a field of the struct of the same name. Unknown keys are errors.
#include <string>

#include "suma/pipeline/pipeline_config.hpp"

namespace suma::config {

/// Overlays `path` onto `config`. Throws ConfigError naming the file, key and line.
void loadPipelineYaml(const std::string& path, pipeline::PipelineConfig& config);

}  // namespace suma::config
