find_package(GeographicLib 2.1 REQUIRED)
suma_add_module(geo
  SOURCES src/version.cpp src/geodesy.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS GeographicLib::GeographicLib)
