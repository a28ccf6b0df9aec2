suma_add_module(preprocess
  SOURCES src/gpu_geometry.cpp src/projection_pass.cpp src/vertex_map_pass.cpp src/normal_map_pass.cpp
          src/preprocessor.cpp src/preprocess_cpu.cpp src/compare.cpp
  PUBLIC_DEPS suma::core suma::gpu)
