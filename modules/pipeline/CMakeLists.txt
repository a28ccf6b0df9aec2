suma_add_module(pipeline
  SOURCES src/suma_pipeline.cpp src/map_export.cpp
  PUBLIC_DEPS suma::core suma::gpu suma::preprocess suma::mapping suma::odometry)
