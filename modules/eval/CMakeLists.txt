suma_add_module(eval
  SOURCES src/placeholder.cpp
  PUBLIC_DEPS suma::core)
