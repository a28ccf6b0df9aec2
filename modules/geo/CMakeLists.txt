find_package(GeographicLib 2.1 REQUIRED)
suma_add_module(geo
  SOURCES src/version.cpp src/geodesy.cpp src/georef.cpp src/georef_io.cpp src/las_writer.cpp src/ply_enu_writer.cpp src/gnss_factors.cpp
  PUBLIC_DEPS suma::core suma::graph
  PRIVATE_DEPS GeographicLib::GeographicLib)
