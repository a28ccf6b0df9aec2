# Cross-check of `suma eval` against evo (docs/eval.md). Included from tests/CMakeLists.txt.
# evo lives in a virtual environment in the build tree: tools/install-evo.sh BUILD_DIR. Without it the
# test is skipped (locally) or fails (CI=true).
if(NOT SUMA_TEST_DATA_DIR)
  set(SUMA_TEST_DATA_DIR ${CMAKE_BINARY_DIR}/testdata)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_executable(make_evo_inputs ${CMAKE_CURRENT_LIST_DIR}/make_evo_inputs.cpp)
target_link_libraries(make_evo_inputs PRIVATE suma::io)
suma_set_warnings(make_evo_inputs)

add_test(NAME eval.evo_crosscheck
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/evo_crosscheck.py
                 $<TARGET_FILE:suma> $<TARGET_FILE:make_evo_inputs>
                 ${SUMA_TEST_DATA_DIR}/kitti_odometry_poses/00.txt
                 ${CMAKE_BINARY_DIR}/evo_crosscheck ${CMAKE_BINARY_DIR}/venv)
set_tests_properties(eval.evo_crosscheck PROPERTIES
  FIXTURES_REQUIRED kitti_data
  SKIP_REGULAR_EXPRESSION "SKIPPED: "
  TIMEOUT 300)
