find_package(CHOLMOD 3 REQUIRED)
find_package(Threads REQUIRED)
suma_add_module(graph
  SOURCES src/version.cpp src/edge_residual.cpp src/cholmod_wrapper.cpp src/pose_graph.cpp src/background_optimiser.cpp
  PUBLIC_DEPS suma::core Threads::Threads
  PRIVATE_DEPS CHOLMOD::CHOLMOD ${CMAKE_DL_LIBS})
