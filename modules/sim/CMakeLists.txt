suma_add_module(sim
  SOURCES src/analytic_scene.cpp
  PUBLIC_DEPS suma::core)
