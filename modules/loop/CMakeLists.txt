suma_add_module(loop
  SOURCES src/candidate_search.cpp src/compose_pass.cpp src/loop_closer.cpp
  PUBLIC_DEPS suma::core suma::gpu suma::mapping suma::odometry)
