# Common helpers for suma modules.

# suma_set_warnings(<target>): the project's warning set, applied to every suma target.
function(suma_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  if(SUMA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# suma_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates library suma_<name> (alias suma::<name>) with include/ as its public include dir.
function(suma_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(suma_${name} STATIC ${ARG_SOURCES})
  add_library(suma::${name} ALIAS suma_${name})
  target_include_directories(suma_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(suma_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(suma_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  suma_set_warnings(suma_${name})
endfunction()
