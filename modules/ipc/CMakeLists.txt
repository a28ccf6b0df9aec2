find_package(LCM 1.3 REQUIRED)
file(GLOB _lcm_types CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
suma_add_lcm_types(suma_lcmtypes TYPES ${_lcm_types})

suma_add_module(ipc
  SOURCES src/scan_codec.cpp src/graph_codec.cpp src/gnss_codec.cpp
  PUBLIC_DEPS suma::core suma_lcmtypes)
target_compile_definitions(suma_ipc PRIVATE SUMA_LCM_VERSION="${LCM_VERSION}")
