suma_add_module(deploy
  SOURCES src/edge_journal.cpp src/graph_node.cpp src/lcm_graph_link.cpp
  PUBLIC_DEPS suma::core suma::ipc suma::graph suma::pipeline)
