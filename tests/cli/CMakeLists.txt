# The `suma` binary as a user runs it: exit codes and messages.
set(SUMA_BIN $<TARGET_FILE:suma>)
set(_env "SUMA_VK_VALIDATION=1")
include(${CMAKE_CURRENT_SOURCE_DIR}/convert.cmake)

add_test(NAME cli.help COMMAND ${SUMA_BIN} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "usage: suma <command>")

add_test(NAME cli.no_command COMMAND ${SUMA_BIN})
set_tests_properties(cli.no_command PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.unknown_command COMMAND ${SUMA_BIN} frobnicate)
set_tests_properties(cli.unknown_command PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.info_reports_lavapipe COMMAND ${SUMA_BIN} info --validation)
set_tests_properties(cli.info_reports_lavapipe PROPERTIES ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "driver: +llvmpipe.*CHOLMOD +3\\.[0-9.]+.*GeographicLib +2\\.[0-9.]+"
  FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")

add_test(NAME cli.info_unknown_option COMMAND ${SUMA_BIN} info --devise 0)
set_tests_properties(cli.info_unknown_option PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.preprocess_synthetic_check
         COMMAND ${SUMA_BIN} preprocess synthetic:courtyard --check --validation
                 --png ${CMAKE_CURRENT_BINARY_DIR}/courtyard)
set_tests_properties(cli.preprocess_synthetic_check PROPERTIES ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "GPU matches the CPU reference"
  FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")

# Bad input: a non-zero exit and a message naming the file and the frame.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad/0000000000.bin "0123456789")
add_test(NAME cli.preprocess_truncated_scan COMMAND ${SUMA_BIN} preprocess ${CMAKE_CURRENT_BINARY_DIR}/bad)
set_tests_properties(cli.preprocess_truncated_scan PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.preprocess_truncated_scan_message
         COMMAND sh -c "${SUMA_BIN} preprocess ${CMAKE_CURRENT_BINARY_DIR}/bad 2>&1; test $? -eq 1"
         COMMAND_EXPAND_LISTS)
set_tests_properties(cli.preprocess_truncated_scan_message PROPERTIES
  PASS_REGULAR_EXPRESSION "bad/0000000000.bin \\(frame 0\\): size 10 bytes is not a multiple of 16")

add_test(NAME cli.preprocess_missing_input COMMAND ${SUMA_BIN} preprocess /nonexistent/scan.bin)
set_tests_properties(cli.preprocess_missing_input PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.preprocess_bad_sensor COMMAND ${SUMA_BIN} preprocess synthetic:courtyard --sensor hdl99)
set_tests_properties(cli.preprocess_bad_sensor PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.bench_preprocess_synthetic
         COMMAND ${SUMA_BIN} bench preprocess synthetic:courtyard --repeat 2 --warmup 1)
set_tests_properties(cli.bench_preprocess_synthetic PROPERTIES
  PASS_REGULAR_EXPRESSION "project +median.*wall +median")
