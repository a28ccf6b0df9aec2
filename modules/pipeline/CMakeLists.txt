suma_add_module(pipeline
  SOURCES src/suma_pipeline.cpp src/map_export.cpp src/optimiser_link.cpp
  PUBLIC_DEPS suma::core suma::gpu suma::preprocess suma::mapping suma::odometry suma::loop suma::graph suma::geo)
