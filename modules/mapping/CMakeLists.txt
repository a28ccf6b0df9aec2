suma_add_module(mapping
  SOURCES src/surfel_map.cpp src/render_passes.cpp src/update_passes.cpp src/compact_pass.cpp
          src/group_scan.cpp src/map_updater.cpp src/mapping_cpu.cpp src/offload_pass.cpp src/host_store.cpp
          src/block_list.cpp
  PUBLIC_DEPS suma::core suma::gpu)
