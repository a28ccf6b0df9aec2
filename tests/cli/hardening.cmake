# Interrupted, hostile and nonsensical runs of `suma run` (issue 18; docs/reliability.md).
set(_hard ${CMAKE_CURRENT_BINARY_DIR}/hardening)
set(_drive52 ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0052_sync)

# SIGINT / SIGTERM in the middle of 0052 (78 scans): exit 130 / 143, the outputs of the scans
# processed, consistent with each other; two signals end it at once; a second run mixes nothing.
add_test(NAME cli.run_interrupted
         COMMAND ${SUMA_NEEDS_DATA} ${_drive52} bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupted_run.sh ${SUMA_BIN} ${_drive52} ${_hard}/interrupted)
set_tests_properties(cli.run_interrupted PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "interrupted-run-ok" FAIL_REGULAR_EXPRESSION "FAIL:|\\[vulkan (error|warning)\\]"
  TIMEOUT 300)

# The real VLP-16 scan of mrpt-common: the preset comes from its packets (model byte 0x22), and
# the map is not empty; forced to the HDL-64E preset it stops with a message naming --sensor.
set(_vlp16_rawlog /usr/share/mrpt/datasets/test_velodyne_VLP16.rawlog)
if(EXISTS ${_vlp16_rawlog})
  add_test(NAME cli.run_vlp16_rawlog_sensor_from_data
           COMMAND sh -c "rm -rf ${_hard}/vlp16 && ${SUMA_BIN} run ${_vlp16_rawlog} --out ${_hard}/vlp16 --validation 2>&1 && \
python3 -c \"import json,sys; r=json.load(open(sys.argv[1])); sys.exit(not (r['map_surfels'] > 100 and r['status'] == 'complete'))\" ${_hard}/vlp16/report.json && echo vlp16-ok")
  set_tests_properties(cli.run_vlp16_rawlog_sensor_from_data PROPERTIES ENVIRONMENT "${_env}"
    PASS_REGULAR_EXPRESSION "sensor vlp16 from the data \\(CObservationVelodyneScan model byte 0x22: VLP-16.*vlp16-ok"
    FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")
  add_test(NAME cli.run_vlp16_rawlog_wrong_sensor
           COMMAND sh -c "${SUMA_BIN} run ${_vlp16_rawlog} --out ${_hard}/vlp16_wrong --sensor kitti_hdl64 2>&1; \
test $? -eq 1 && test ! -e ${_hard}/vlp16_wrong/report.json && echo wrong-sensor-refused")
  set_tests_properties(cli.run_vlp16_rawlog_wrong_sensor PROPERTIES PASS_REGULAR_EXPRESSION
    "test_velodyne_VLP16\\.rawlog \\(frame 0\\): the points fall on 10 of the 42 image rows of sensor 'kitti_hdl64'.*choose its sensor with --sensor.*wrong-sensor-refused")
endif()

# A KITTI drive forced onto a sensor whose field of view misses the beams (a YAML sensor looking up).
file(WRITE ${_hard}/looking_up.yaml "sensor:\n  name: looking_up\n  width: 900\n  height: 64\n  fov_up_deg: 45.0\n  fov_down_deg: 25.0\n  min_range_m: 2.0\n  max_range_m: 75.0\n")
add_test(NAME cli.run_kitti_wrong_sensor
         COMMAND ${SUMA_NEEDS_DATA} ${_drive} sh -c "${SUMA_BIN} run ${_drive} --out ${_hard}/kitti_wrong --sensor ${_hard}/looking_up.yaml --max-scans 3 2>&1; test $? -eq 1 && echo refused")
set_tests_properties(cli.run_kitti_wrong_sensor PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data PASS_REGULAR_EXPRESSION
  "2011_09_26_drive_0048_sync \\(frame 0\\): [0-9]+ of [0-9]+ points in range lie outside the vertical field of view of sensor 'looking_up'.*--sensor.*refused")

# A simulated VLP-16 drive is a KITTI layout, whose preset (HDL-64E) it does not fit: without --sensor
# and without the sensor.txt that suma sim writes (a drive from elsewhere in this layout) the run stops
# at frame 0 naming --sensor, instead of running on nonsense.
add_test(NAME cli.run_sim_vlp16_needs_sensor
         COMMAND sh -c "rm -rf ${_hard}/sim16 && ${SUMA_BIN} sim --out ${_hard}/sim16 --scans 2 --sensor vlp16 > /dev/null && \
rm ${_hard}/sim16/sequences/00/sensor.txt && \
${SUMA_BIN} run ${_hard}/sim16/sequences/00 --out ${_hard}/sim16/run 2>&1; test $? -eq 1 && echo refused")
set_tests_properties(cli.run_sim_vlp16_needs_sensor PROPERTIES PASS_REGULAR_EXPRESSION
  "sensor kitti_hdl64 from the data \\(KITTI layout.*sequences/00 \\(frame 0\\): .*sensor 'kitti_hdl64'.*--sensor.*refused")
# With suma sim's sensor.txt the same drive names its sensor (and its elevation offset, 0 for the
# VLP-16: decision 116), and runs without --sensor.
add_test(NAME cli.run_sim_vlp16_names_its_sensor
         COMMAND sh -c "rm -rf ${_hard}/sim16n && ${SUMA_BIN} sim --out ${_hard}/sim16n --scans 3 --sensor vlp16 > /dev/null && \
grep -qx 'sensor: vlp16' ${_hard}/sim16n/sequences/00/sensor.txt && grep -qx 'elevation_offset_deg: 0' ${_hard}/sim16n/sequences/00/sensor.txt && \
${SUMA_BIN} run ${_hard}/sim16n/sequences/00 --out ${_hard}/sim16n/run --no-loops 2>&1 && echo ran")
set_tests_properties(cli.run_sim_vlp16_names_its_sensor PROPERTIES PASS_REGULAR_EXPRESSION
  "sensor vlp16 from the data \\(suma sim's .*sim16n/sequences/00/sensor.txt.*ran")
# A sensor.txt that says nothing suma knows stops the run naming the file and the line.
add_test(NAME cli.run_bad_sensor_txt
         COMMAND sh -c "rm -rf ${_hard}/simbad && ${SUMA_BIN} sim --out ${_hard}/simbad --scans 2 > /dev/null && \
printf 'sensor: kitti_hdl64\\nelevation_offset_deg: lots\\n' > ${_hard}/simbad/sequences/00/sensor.txt && \
${SUMA_BIN} run ${_hard}/simbad/sequences/00 --out ${_hard}/simbad/run 2>&1; test $? -eq 1 && echo refused")
set_tests_properties(cli.run_bad_sensor_txt PROPERTIES PASS_REGULAR_EXPRESSION
  "simbad/sequences/00/sensor.txt: line 2: not a finite number near 'lots'.*refused"
  FAIL_REGULAR_EXPRESSION "sensor.txt \\(frame")  # a line of sensor.txt is no scan
add_test(NAME cli.run_unknown_sensor_txt
         COMMAND sh -c "rm -rf ${_hard}/simunk && ${SUMA_BIN} sim --out ${_hard}/simunk --scans 2 > /dev/null && \
printf 'sensor: hdl99\\nelevation_offset_deg: 0\\n' > ${_hard}/simunk/sequences/00/sensor.txt && \
${SUMA_BIN} run ${_hard}/simunk/sequences/00 --out ${_hard}/simunk/run 2>&1; test $? -eq 1 && echo refused")
set_tests_properties(cli.run_unknown_sensor_txt PROPERTIES PASS_REGULAR_EXPRESSION
  "simunk/sequences/00/sensor.txt.*line 1.*'hdl99' is not a sensor preset \\(kitti_hdl64.*refused")

# Hostile output places, each in a private mount namespace (tmpfs mounts; skipped where unshare -m is
# refused): read-only, not writable for the user, full disk (map, stats), spill directory gone,
# removed while open, full spill disk.
add_test(NAME cli.run_hostile_outputs
         COMMAND ${SUMA_NEEDS_DATA} ${_drive52} bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_outputs.sh ${SUMA_BIN} ${_drive52} ${_hard}/hostile)
set_tests_properties(cli.run_hostile_outputs PROPERTIES FIXTURES_REQUIRED kitti_data ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "hostile-outputs-ok" FAIL_REGULAR_EXPRESSION "FAIL:|\\[vulkan (error|warning)\\]"
  SKIP_RETURN_CODE 77 TIMEOUT 300)

# suma odometry stopped by SIGTERM (nothing published on its memq://): exit 0, as a live process
# ends, and a report that says it was interrupted (decision 73).
add_test(NAME cli.odometry_sigterm_report
         COMMAND sh -c "rm -rf ${_hard}/odo; mkdir -p ${_hard}/odo || exit 1; \
${SUMA_BIN} odometry --lcm memq:// --out ${_hard}/odo/run --no-loops 2> ${_hard}/odo/log & pid=$!; \
i=0; until grep -q 'waiting for scans' ${_hard}/odo/log; do sleep 0.05; i=$((i+1)); [ $i -lt 1200 ] || exit 1; done; \
kill -TERM $pid; wait $pid; rc=$?; cat ${_hard}/odo/log; test $rc -eq 0 && \
grep -q '\"interrupted\": true' ${_hard}/odo/run/report.json && grep -q '\"signal\": \"SIGTERM\"' ${_hard}/odo/run/report.json && \
grep -q '\"outputs\": \\[\"stats.csv\", \"report.json\"\\]' ${_hard}/odo/run/report.json && echo odometry-sigterm-ok")
set_tests_properties(cli.odometry_sigterm_report PROPERTIES ENVIRONMENT "${_env}" PASS_REGULAR_EXPRESSION "odometry-sigterm-ok")

# The long soak's machinery (tools/soak.sh; the soaks themselves: docs/reliability.md, "Long soak"):
# a 60-scan drive through the three processes over udpm in a private network namespace, every
# verdict passed; doctored samples (descriptor, thread, RSS growth, spill file) fail their verdicts.
add_test(NAME cli.soak_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak_short.sh ${SUMA_BIN} ${PROJECT_SOURCE_DIR}/tools/soak.sh ${_hard}/soak)
set_tests_properties(cli.soak_short PROPERTIES ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "soak-short-ok" FAIL_REGULAR_EXPRESSION "FAIL:|\\[vulkan (error|warning)\\]"
  SKIP_RETURN_CODE 77 TIMEOUT 120)
