find_package(CHOLMOD 3 REQUIRED)
suma_add_module(graph
  SOURCES src/version.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS CHOLMOD::CHOLMOD)
