# suma_add_shader_library(<target> INCLUDE_DIR <dir> SHADERS <a.comp> ...)
#
# Each GLSL compute shader is compiled to SPIR-V with glslangValidator at build time (into the build
# tree), checked with spirv-val, and embedded as a uint32_t array. The library exposes
# suma::shaders::spirv("<name>") where <name> is the shader path below shaders/ without extension,
# for example "preprocess/project". A shader that fails to compile or validate fails the build.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
set(SUMA_SPIRV_TARGET_ENV vulkan1.2 CACHE STRING "glslang --target-env for compute shaders")

function(suma_add_shader_library target)
  cmake_parse_arguments(ARG "" "INCLUDE_DIR" "SHADERS" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
  set(headers)
  set(entries)
  set(includes)
  foreach(src IN LISTS ARG_SHADERS)
    file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    string(REGEX REPLACE "\\.comp$" "" name "${rel}")
    string(MAKE_C_IDENTIFIER "suma_spv_${name}" var)
    set(spv ${out_dir}/${name}.spv)
    set(hdr ${out_dir}/${name}.spv.h)
    get_filename_component(hdr_dir ${hdr} DIRECTORY)
    add_custom_command(
      OUTPUT ${spv} ${hdr}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${hdr_dir}
      COMMAND ${GLSLANG_VALIDATOR} --target-env ${SUMA_SPIRV_TARGET_ENV} -I${ARG_INCLUDE_DIR}
              --depfile ${spv}.d -o ${spv} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
      COMMAND ${SPIRV_VAL} --target-env ${SUMA_SPIRV_TARGET_ENV} ${spv}
      COMMAND ${GLSLANG_VALIDATOR} --target-env ${SUMA_SPIRV_TARGET_ENV} -I${ARG_INCLUDE_DIR}
              --vn ${var} -o ${hdr} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
      DEPFILE ${spv}.d
      COMMENT "GLSL -> SPIR-V (validated): ${rel}"
      VERBATIM)
    list(APPEND headers ${hdr})
    string(APPEND includes "#include \"${name}.spv.h\"\n")
    string(APPEND entries "    {\"${name}\", {${var}, sizeof(${var}) / sizeof(${var}[0])}},\n")
  endforeach()
  set(registry ${CMAKE_CURRENT_BINARY_DIR}/shader_registry.cpp)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/shader_registry.cpp.in ${registry} @ONLY)
  add_library(${target} STATIC ${registry} ${headers})
  target_include_directories(${target} PRIVATE ${out_dir}
                             PUBLIC ${PROJECT_SOURCE_DIR}/shaders/include)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
