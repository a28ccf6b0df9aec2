# Tests: one GoogleTest binary per module, plus command-line tests of the `suma` binary.
# Every GPU test runs with the Khronos validation layer on and fails on any message.
include(GoogleTest)

set(SUMA_DATA_DIR "$ENV{SUMA_DATA_DIR}" CACHE PATH "Folder of the KITTI archives (default ../shared/data)")
if(NOT SUMA_DATA_DIR)
  get_filename_component(SUMA_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
set(SUMA_TEST_DATA_DIR ${CMAKE_BINARY_DIR}/testdata)
# Prefix of a command-line test's COMMAND that needs unpacked data: `${SUMA_NEEDS_DATA} PATH CMD...`
# runs CMD when PATH exists, else exits 77 (give the test SKIP_RETURN_CODE 77), or 1 when CI=true.
set(SUMA_NEEDS_DATA bash ${PROJECT_SOURCE_DIR}/tests/support/require-data.sh)

# The archives are read-only and outside the project: unpack them into the build tree once.
add_test(NAME unpack_kitti_data
         COMMAND bash ${PROJECT_SOURCE_DIR}/tools/unpack-data.sh ${SUMA_DATA_DIR} ${SUMA_TEST_DATA_DIR})
set_tests_properties(unpack_kitti_data PROPERTIES FIXTURES_SETUP kitti_data)

add_library(suma_test_support STATIC support/test_data.cpp support/gpu_test.cpp support/netns.cpp
            support/pcap_replay.cpp)
target_include_directories(suma_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(suma_test_support PUBLIC suma::gpu GTest::gtest)
target_compile_definitions(suma_test_support PRIVATE SUMA_TEST_DATA_DIR="${SUMA_TEST_DATA_DIR}")
suma_set_warnings(suma_test_support)

function(suma_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE suma_test_support GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE SUMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  suma_set_warnings(${name})
  # SERIAL: timing-sensitive tests (a live sensor's packets do not wait) run alone under ctest -j.
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 30
    PROPERTIES
      ENVIRONMENT SUMA_VK_VALIDATION=1
      FIXTURES_REQUIRED kitti_data
      RUN_SERIAL ${serial}
      TIMEOUT ${ARG_TIMEOUT})
endfunction()

suma_add_test(test_core SOURCES core/test_sensor.cpp core/test_sensor_fit.cpp core/test_png.cpp core/test_json.cpp core/test_units.cpp
              core/test_se3.cpp core/test_trajectory.cpp LIBS suma::core)
suma_add_test(test_config SOURCES config/test_sensor_yaml.cpp LIBS suma::config)
suma_add_test(test_gpu SOURCES gpu/test_context.cpp gpu/test_buffer.cpp gpu/test_validation.cpp
              LIBS suma::gpu)
suma_add_test(test_preprocess
  SOURCES preprocess/test_synthetic.cpp preprocess/test_kitti.cpp preprocess/test_edge_cases.cpp preprocess/test_deskew.cpp
  LIBS suma::preprocess suma::sim suma::io)
suma_add_test(test_io SOURCES io/test_kitti_bin.cpp LIBS suma::io)
suma_add_test(test_sources SOURCES io/test_kitti_sources.cpp io/test_gnss_csv.cpp LIBS suma::io)
# MRPT itself too: a test writes a rawlog with actions, as MRPT's own tools do.
find_package(MRPT 2.5 REQUIRED COMPONENTS obs)
suma_add_test(test_rawlog SOURCES io/test_rawlog.cpp LIBS suma::io mrpt::obs)
suma_add_test(test_eval SOURCES eval/test_eval.cpp eval/test_trajectory_io.cpp LIBS suma::eval suma::io)
include(${CMAKE_CURRENT_SOURCE_DIR}/eval/evo.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/eval/cli.cmake)
suma_add_test(test_odometry SOURCES odometry/test_icp.cpp LIBS suma::odometry suma::preprocess suma::sim suma::io)
suma_add_test(test_mapping SOURCES mapping/test_map.cpp mapping/test_update_cpu.cpp mapping/test_offload.cpp LIBS suma::mapping suma::preprocess suma::sim suma::io)
suma_add_test(test_pipeline SOURCES pipeline/test_pipeline.cpp pipeline/test_pose_graph_link.cpp pipeline/test_map_export.cpp
              pipeline/test_deskew_drive.cpp LIBS suma::pipeline suma::sim suma::io suma::eval)
suma_add_test(test_graph SOURCES graph/test_graph.cpp graph/test_position_priors.cpp LIBS suma::graph)
# The simulated drives take 3-5 minutes each on lavapipe (320-330 HDL-64E scans with loop closure),
# up to 12 minutes on a loaded machine.
suma_add_test(test_loop SOURCES loop/test_loop.cpp LIBS suma::loop suma::pipeline suma::sim suma::eval TIMEOUT 1800)
suma_add_test(test_ipc SOURCES ipc/test_scan_roundtrip.cpp ipc/test_gnss_codec.cpp LIBS suma::ipc suma::io)
# The inputs the fuzzers found (and their seeds) replayed through the fuzz targets' input functions
# (tests/fuzz; the fuzzers themselves: tools/fuzz.sh, clang).
suma_add_test(test_fuzz_regressions SOURCES fuzz/test_regressions.cpp LIBS suma::io suma::config)
target_compile_definitions(test_fuzz_regressions PRIVATE SUMA_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
# The rawlog and NMEA ones: io and hwdrivers only (no pipeline), for the sanitizer subset of CI.
suma_add_test(test_fuzz_regressions_mrpt SOURCES fuzz/test_regressions_mrpt.cpp LIBS suma::io suma::hwdrivers)
target_compile_definitions(test_fuzz_regressions_mrpt PRIVATE SUMA_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
suma_add_test(test_sim SOURCES sim/test_sim.cpp LIBS suma::sim suma::io suma::geo)
suma_add_test(test_geo SOURCES geo/test_geo.cpp geo/test_georef.cpp LIBS suma::geo)

add_subdirectory(cli)
add_subdirectory(viewer)
suma_add_test(test_deploy SOURCES deploy/test_deploy.cpp deploy/test_process_resources.cpp deploy/test_graph_memory.cpp
              LIBS suma::deploy)
# `suma graph` as a process over udpm in a private network namespace (skipped where unshare is refused).
suma_add_test(test_graph_process SOURCES deploy/test_graph_process.cpp LIBS suma::deploy TIMEOUT 120)
target_compile_definitions(test_graph_process PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_graph_process suma)
# The driver shim and the odometry's LCM side over memq (a real KITTI raw drive).
suma_add_test(test_deploy_nodes SOURCES deploy/test_nodes.cpp LIBS suma::deploy suma::io TIMEOUT 120)
# suma driver + suma odometry over udpm in a private network namespace == suma run (0048, 0052).
suma_add_test(test_deployment_equivalence SOURCES deploy/test_deployment_equivalence.cpp LIBS suma::deploy TIMEOUT 900)
target_compile_definitions(test_deployment_equivalence PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_deployment_equivalence suma)
# suma up: the whole deployment in a namespace; the graph killed and restarted; SIGINT stops in order.
suma_add_test(test_launcher SOURCES deploy/test_launcher.cpp LIBS suma::deploy TIMEOUT 300)
target_compile_definitions(test_launcher PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_launcher suma)
# The deployment on a simulated loop drive, the graph killed during the loops (3-5 minutes on lavapipe).
suma_add_test(test_loop_deployment SOURCES deploy/test_loop_deployment.cpp LIBS suma::eval suma::io suma::ipc
              TIMEOUT 1800)
target_compile_definitions(test_loop_deployment PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_loop_deployment suma)
# Online GNSS factors in `suma graph` (decision 104): the deployment against `suma run` online.
suma_add_test(test_gnss_deployment SOURCES deploy/test_gnss_deployment.cpp LIBS suma::io TIMEOUT 300)
target_compile_definitions(test_gnss_deployment PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_gnss_deployment suma)
# Live sensors through MRPT's drivers (modules/hwdrivers) on the real captures; the live driver
# (suma driver -> suma-hwdriver) over UDP and udpm in a private network namespace.
suma_add_test(test_hwdrivers SOURCES hwdrivers/test_velodyne.cpp hwdrivers/test_nmea.cpp hwdrivers/test_sim_pcap.cpp
              LIBS suma::hwdrivers suma::geo suma::io suma::sim TIMEOUT 120)
target_compile_definitions(test_hwdrivers PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_hwdrivers suma)
suma_add_test(test_live_driver SOURCES hwdrivers/test_live_driver.cpp LIBS suma::ipc suma::io suma::eval util
              TIMEOUT 300 SERIAL)
target_compile_definitions(test_live_driver PRIVATE SUMA_BIN="$<TARGET_FILE:suma>")
add_dependencies(test_live_driver suma suma-hwdriver)
