# Every compute shader of the project; names are paths below shaders/ without ".comp".
suma_add_shader_library(suma_shaders
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  SHADERS
    preprocess/project.comp
    preprocess/vertex_map.comp
    preprocess/normal_map.comp
    mapping/render.comp
    mapping/model_resolve.comp
    mapping/associate.comp
    mapping/update.comp
    mapping/create_count.comp
    mapping/scan_groups.comp
    mapping/create_write.comp
    mapping/maintain.comp
    mapping/compact_count.comp
    mapping/compact_scatter.comp
    mapping/offload_count.comp
    mapping/offload_scatter.comp
    odometry/icp.comp
    loop/compose.comp)
add_library(suma::shaders ALIAS suma_shaders)
