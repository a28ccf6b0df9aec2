find_package(MRPT 2.5 REQUIRED COMPONENTS obs maps)
suma_add_module(io
  SOURCES
    src/kitti_bin.cpp src/mrpt_version.cpp
    src/open_source.cpp src/kitti_common.cpp src/kitti_odometry.cpp src/kitti_raw.cpp src/oxts.cpp
    src/prefetcher.cpp
    src/rawlog_source.cpp src/rawlog_writer.cpp
    src/trajectory_io.cpp src/gnss_csv.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS mrpt::obs mrpt::maps)
