find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)  # the PNG writer's deflate
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
suma_add_module(core
  SOURCES src/sensor.cpp src/sensor_fit.cpp src/errors.cpp src/png.cpp src/crc32.cpp src/json.cpp src/units.cpp src/se3.cpp src/trajectory.cpp
          src/pose_graph_edge.cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB)
