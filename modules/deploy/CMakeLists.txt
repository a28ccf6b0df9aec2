find_package(yaml-cpp 0.7 REQUIRED)
suma_add_module(deploy
  SOURCES src/edge_journal.cpp src/graph_node.cpp src/lcm_graph_link.cpp src/driver_node.cpp
          src/odometry_node.cpp src/supervisor.cpp src/lcm_preflight.cpp
          src/lcm_log_source.cpp src/process_resources.cpp
  PUBLIC_DEPS suma::core suma::ipc suma::graph suma::pipeline suma::io
  PRIVATE_DEPS yaml-cpp)
