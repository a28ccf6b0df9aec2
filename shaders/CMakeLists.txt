# Every compute shader of the project; names are paths below shaders/ without ".comp".
suma_add_shader_library(suma_shaders
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include
  SHADERS
    preprocess/project.comp
    preprocess/vertex_map.comp
    preprocess/normal_map.comp)
add_library(suma::shaders ALIAS suma_shaders)
