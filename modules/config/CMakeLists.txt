find_package(yaml-cpp 0.7 REQUIRED)
suma_add_module(config
  SOURCES src/sensor_yaml.cpp src/pipeline_yaml.cpp
  PUBLIC_DEPS suma::core suma::pipeline
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(suma_config PUBLIC SUMA_SENSOR_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/sensors")
