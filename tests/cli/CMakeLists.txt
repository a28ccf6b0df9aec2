# The `suma` binary as a user runs it: exit codes and messages.
set(SUMA_BIN $<TARGET_FILE:suma>)
set(_env "SUMA_VK_VALIDATION=1")
include(${CMAKE_CURRENT_SOURCE_DIR}/convert.cmake)

# The option parser on its own (compiled from tools/cli).
suma_add_test(test_cli_args SOURCES test_args.cpp ${PROJECT_SOURCE_DIR}/tools/cli/args.cpp)
target_include_directories(test_cli_args PRIVATE ${PROJECT_SOURCE_DIR}/tools/cli)
# The capacity warnings of suma run / suma odometry (decision 114), with the outputs they live in.
suma_add_test(test_cli_capacity SOURCES test_capacity_warnings.cpp ${PROJECT_SOURCE_DIR}/tools/cli/run_outputs.cpp
              ${PROJECT_SOURCE_DIR}/tools/cli/run_report.cpp ${PROJECT_SOURCE_DIR}/tools/cli/stop_signal.cpp
              ${PROJECT_SOURCE_DIR}/tools/cli/output_dir.cpp ${PROJECT_SOURCE_DIR}/tools/cli/georef_export.cpp
              ${PROJECT_SOURCE_DIR}/tools/cli/args.cpp
              LIBS suma::pipeline suma::eval suma::io suma::geo)
target_include_directories(test_cli_capacity PRIVATE ${PROJECT_SOURCE_DIR}/tools/cli)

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

# suma run: outputs, and bad scans (stop by default, skip and count on request).
set(_drive ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0048_sync)
set(_run_out ${CMAKE_CURRENT_BINARY_DIR}/run0048)
add_test(NAME cli.run_kitti_raw
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "rm -rf ${_run_out} && ${SUMA_BIN} run ${_drive} --out ${_run_out} --max-scans 6 --validation && \
for f in poses_kitti.txt poses_kitti_cam0.txt poses_tum.txt map.ply stats.csv report.json ground_truth_oxts_gps.txt ground_truth_oxts_ins.txt; do test -s ${_run_out}/$f || { echo missing $f; exit 1; }; done && \
test $(wc -l < ${_run_out}/poses_kitti.txt) -eq 6 && test $(wc -l < ${_run_out}/stats.csv) -eq 7 && \
grep -q '\"frames\": 6' ${_run_out}/report.json && grep -q llvmpipe ${_run_out}/report.json && head -c 3 ${_run_out}/map.ply | grep -q ply && \
grep -q '\"loop_closure\": {\"enabled\": true' ${_run_out}/report.json && \
grep -q '\"against_ground_truth\": {\"reference\": \"oxts_ins\", \"checked\": 0, \"off\": 0,' ${_run_out}/report.json && \
grep -q '\"sensor\": {\"name\": \"kitti_hdl64\", \"width\": 900, \"height\": 64, \"fov_up_deg\": 3.205, \"fov_down_deg\": -24.795,' ${_run_out}/report.json && \
head -1 ${_run_out}/stats.csv | grep -q ',rss_mib,' && grep -q '\"peak_rss_before_export_mib\": [1-9]' ${_run_out}/report.json && \
grep -q '\"spill_file_mib\": 0,' ${_run_out}/report.json && \
head -1 ${_run_out}/stats.csv | grep -q ',gpu_compact_ms,surfels_render_model,surfels_map_update,surfels_compact$' && \
awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i} NR==4{ok=$c[\"surfels_render_model\"]>0 && $c[\"surfels_map_update\"]>=$c[\"surfels_render_model\"] && $c[\"surfels_map_update\"]<=$c[\"surfels\"]} END{exit !ok}' ${_run_out}/stats.csv && \
test $(grep -c '<polyline data-series=' ${_run_out}/timing.svg) -eq 3 && test $(grep -c '<polygon data-series=' ${_run_out}/timing.svg) -eq 6 && echo run-outputs-ok")
set_tests_properties(cli.run_kitti_raw PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "run-outputs-ok" FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")

# A copy of the drive's first 6 scans with scan 3 truncated.
set(_bad ${CMAKE_CURRENT_BINARY_DIR}/bad_drive/2011_09_26)
add_test(NAME cli.run_make_bad_drive
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "rm -rf ${_bad} && mkdir -p ${_bad}/d_sync/velodyne_points/data ${_bad}/d_sync/oxts && \
cp ${SUMA_TEST_DATA_DIR}/2011_09_26/calib_*.txt ${_bad}/ && \
for i in 0 1 2 3 4 5; do cp ${_drive}/velodyne_points/data/000000000$i.bin ${_bad}/d_sync/velodyne_points/data/; done && \
head -6 ${_drive}/velodyne_points/timestamps.txt > ${_bad}/d_sync/velodyne_points/timestamps.txt && \
truncate -s 1000 ${_bad}/d_sync/velodyne_points/data/0000000003.bin")
set_tests_properties(cli.run_make_bad_drive PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data FIXTURES_SETUP bad_drive)
add_test(NAME cli.run_bad_scan_stops
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} run ${_bad}/d_sync --out ${CMAKE_CURRENT_BINARY_DIR}/run_bad 2>&1; test $? -eq 1")
set_tests_properties(cli.run_bad_scan_stops PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED bad_drive
  PASS_REGULAR_EXPRESSION "0000000003.bin \\(frame 3\\): size 1000 bytes is not a multiple of 16")
add_test(NAME cli.run_bad_scan_skipped
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} run ${_bad}/d_sync --out ${CMAKE_CURRENT_BINARY_DIR}/run_skip --skip-bad-scans 2>&1 && \
test $(wc -l < ${CMAKE_CURRENT_BINARY_DIR}/run_skip/poses_kitti.txt) -eq 6 && grep -q ',skipped,' ${CMAKE_CURRENT_BINARY_DIR}/run_skip/stats.csv && echo skip-ok")
set_tests_properties(cli.run_bad_scan_skipped PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED bad_drive
  PASS_REGULAR_EXPRESSION "6 scans \\(1 skipped.*skip-ok")
# The files as they are, in the paper's image (docs/sensor-kitti-as-recorded.yaml, decision 118).
add_test(NAME cli.run_kitti_as_recorded
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} run ${_drive} --out ${CMAKE_CURRENT_BINARY_DIR}/run_as_recorded --max-scans 3 --no-loops \
--no-kitti-vertical-correction --config ${PROJECT_SOURCE_DIR}/docs/sensor-kitti-as-recorded.yaml && \
grep -q '\"fov_up_deg\": 3, \"fov_down_deg\": -25,' ${CMAKE_CURRENT_BINARY_DIR}/run_as_recorded/report.json && echo as-recorded-ok")
set_tests_properties(cli.run_kitti_as_recorded PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "3 scans \\(0 skipped, 0 lost.*as-recorded-ok")
add_test(NAME cli.run_no_loops
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} run ${_drive} --out ${CMAKE_CURRENT_BINARY_DIR}/run_no_loops --max-scans 3 --no-loops && \
grep -q '\"loop_closure\": {\"enabled\": false' ${CMAKE_CURRENT_BINARY_DIR}/run_no_loops/report.json && echo no-loops-ok")
set_tests_properties(cli.run_no_loops PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data PASS_REGULAR_EXPRESSION "no-loops-ok")
add_test(NAME cli.run_needs_out COMMAND ${SUMA_BIN} run ${_drive})
set_tests_properties(cli.run_needs_out PROPERTIES WILL_FAIL TRUE)

# suma sim writes a sequence that suma run reads, with its ground truth.
set(_sim_out ${CMAKE_CURRENT_BINARY_DIR}/sim3)
add_test(NAME cli.sim_then_run
         COMMAND sh -c "rm -rf ${_sim_out} && ${SUMA_BIN} sim --out ${_sim_out} --scans 4 --sensor vlp16 && \
test -s ${_sim_out}/sequences/00/velodyne/000003.bin && test $(wc -l < ${_sim_out}/poses/00.txt) -eq 4 && \
${SUMA_BIN} run ${_sim_out}/sequences/00 --out ${_sim_out}/run --sensor vlp16 && \
test -s ${_sim_out}/run/ground_truth_kitti_poses.txt && echo sim-run-ok")
set_tests_properties(cli.sim_then_run PROPERTIES PASS_REGULAR_EXPRESSION "sim-run-ok")
add_test(NAME cli.sim_bad_route COMMAND ${SUMA_BIN} sim --out ${CMAKE_CURRENT_BINARY_DIR}/sim_bad --route nowhere)
set_tests_properties(cli.sim_bad_route PROPERTIES WILL_FAIL TRUE)

# suma sim: numbers are checked whole, lists by count (Args::doubleValue, Args::doubleList).
function(suma_sim_usage_test name pattern)
  add_test(NAME cli.sim_${name}
           COMMAND sh -c "\"$0\" sim --out ${CMAKE_CURRENT_BINARY_DIR}/sim_usage \"$@\" 2>&1; test $? -eq 2"
                   ${SUMA_BIN} ${ARGN})
  set_tests_properties(cli.sim_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${pattern}")
endfunction()
suma_sim_usage_test(bad_speed "option --speed expects a number, got '8km/h'" --speed 8km/h)
suma_sim_usage_test(nan_block "option --block expects a number, got 'nan'" --block nan)
suma_sim_usage_test(origin_three "option --origin expects 2 numbers separated by commas, got '49,8.4,3'"
                    --origin 49,8.4,3)
suma_sim_usage_test(origin_bad "option --origin expects numbers separated by commas, got 'x' in '49,x'"
                    --origin 49,x)
suma_sim_usage_test(beam_errors_negative "--beam-errors EL,AZ,R are 1-sigma sizes: none may be negative"
                    --beam-errors -0.1,0,0)
suma_sim_usage_test(beam_errors_two "option --beam-errors expects 3 numbers separated by commas"
                    --beam-errors 0.1,0)
suma_sim_usage_test(range_noise_three "--range-noise expects S or S,K" --range-noise 0.02,0,1)

# suma graph: the optimiser process (its behaviour: tests/deploy).
add_test(NAME cli.graph_help COMMAND ${SUMA_BIN} graph --help)
set_tests_properties(cli.graph_help PROPERTIES PASS_REGULAR_EXPRESSION "journal.*acknowledges")
add_test(NAME cli.graph_bad_geo_origin COMMAND sh -c "${SUMA_BIN} graph --lcm memq:// --journal ${CMAKE_CURRENT_BINARY_DIR}/graph_origin/j --geo-origin 95,8,100 2>&1; test $? -eq 1")
set_tests_properties(cli.graph_bad_geo_origin PROPERTIES PASS_REGULAR_EXPRESSION "latitude 95.* outside")
add_test(NAME cli.graph_needs_journal COMMAND ${SUMA_BIN} graph --lcm memq://)
set_tests_properties(cli.graph_needs_journal PROPERTIES WILL_FAIL TRUE)

# suma bench lcm: the scan messages' encode / decode cost, after a bit-identity check.
add_test(NAME cli.bench_lcm_kitti_raw COMMAND ${SUMA_NEEDS_DATA} ${_drive} ${SUMA_BIN} bench lcm ${_drive} --max-scans 2 --repeat 1)
set_tests_properties(cli.bench_lcm_kitti_raw PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data
  PASS_REGULAR_EXPRESSION "round-trips bit-identical.*encode +median.*decode +median.*message +median 1\\.[0-9]+ MiB")
# suma bench render: the renders of paper steps 3a / 5a on a real drive's map, after the model view
# is checked against the CPU reference; the validation layer on (any message fails the command).
add_test(NAME cli.bench_render_kitti_raw
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} ${SUMA_BIN} bench render ${_drive} --max-scans 6 --repeat 2 --validation)
set_tests_properties(cli.bench_render_kitti_raw PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data
  PASS_REGULAR_EXPRESSION "map of the first 6 scans.*CPU reference: (99|100)\\.[0-9]+ % same winner.*model view +median.*slots [1-9][0-9]*.*index map +median")
add_test(NAME cli.bench_render_one_scan
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} bench render ${_drive} --max-scans 1 2>&1; test $? -eq 2")
set_tests_properties(cli.bench_render_one_scan PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data
  PASS_REGULAR_EXPRESSION "at least 2 scans: .*0048_sync has 22, --max-scans 1")
include(${CMAKE_CURRENT_SOURCE_DIR}/georef.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/hardening.cmake)
