find_package(Threads REQUIRED)
suma_add_module(sim
  SOURCES src/analytic_scene.cpp src/scene.cpp src/city.cpp src/lidar_model.cpp src/routes.cpp
          src/dataset_writer.cpp src/rings.cpp src/vehicles.cpp src/velodyne_pcap.cpp
  PUBLIC_DEPS suma::core
  PRIVATE_DEPS suma::io suma::geo Threads::Threads)
