# suma_add_lcm_types(<target> TYPES a.lcm ...)   (paths relative to the calling directory or absolute)
# The caller finds LCM first (find_package(LCM)).
# Generates C++ headers with lcm-gen into the build tree (<build>/.../gen/<package>/<type>.hpp) and
# exposes them through an INTERFACE library that links LCM.
function(suma_add_lcm_types target)
  cmake_parse_arguments(ARG "" "" "TYPES" ${ARGN})
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(outputs)
  foreach(lcm IN LISTS ARG_TYPES)
    get_filename_component(src ${lcm} ABSOLUTE)
    file(STRINGS ${src} pkg_line REGEX "^package +[A-Za-z0-9_]+ *;")
    string(REGEX REPLACE "^package +([A-Za-z0-9_]+).*" "\\1" pkg "${pkg_line}")
    get_filename_component(type ${lcm} NAME_WE)
    if(NOT pkg)
      message(FATAL_ERROR "${lcm}: no 'package' line")
    endif()
    set(hpp ${gen_dir}/${pkg}/${type}.hpp)
    add_custom_command(
      OUTPUT ${hpp}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
      COMMAND LCM::lcm-gen -x --cpp-std c++11 --cpp-hpath ${gen_dir} ${src}
      DEPENDS ${src}
      COMMENT "lcm-gen ${lcm}"
      VERBATIM)
    list(APPEND outputs ${hpp})
  endforeach()
  add_custom_target(${target}_gen DEPENDS ${outputs})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} SYSTEM INTERFACE ${gen_dir})  # generated code: not ours to lint
  target_link_libraries(${target} INTERFACE LCM::LCM)
endfunction()
