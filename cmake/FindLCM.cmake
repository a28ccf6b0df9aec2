# FindLCM: LCM 1.3 (Debian's liblcm-dev ships only pkg-config). Exports LCM::LCM and LCM::lcm-gen.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PC_LCM QUIET IMPORTED_TARGET lcm)
find_program(LCM_GEN_EXECUTABLE lcm-gen)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LCM
  REQUIRED_VARS PC_LCM_FOUND LCM_GEN_EXECUTABLE
  VERSION_VAR PC_LCM_VERSION
  REASON_FAILURE_MESSAGE "install liblcm-dev liblcm-bin libglib2.0-dev (lcm.pc requires glib-2.0)")

if(LCM_FOUND AND NOT TARGET LCM::LCM)
  set(LCM_VERSION "${PC_LCM_VERSION}")
  add_library(LCM::LCM INTERFACE IMPORTED)
  set_target_properties(LCM::LCM PROPERTIES INTERFACE_LINK_LIBRARIES PkgConfig::PC_LCM)
  add_executable(LCM::lcm-gen IMPORTED)
  set_target_properties(LCM::lcm-gen PROPERTIES IMPORTED_LOCATION "${LCM_GEN_EXECUTABLE}")
endif()
mark_as_advanced(LCM_GEN_EXECUTABLE)
