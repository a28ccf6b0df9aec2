find_package(MRPT 2.5 REQUIRED COMPONENTS obs maps)
suma_add_module(io
  SOURCES src/kitti_bin.cpp src/mrpt_version.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS mrpt::obs mrpt::maps)
