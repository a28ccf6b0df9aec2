# Georeferenced outputs (docs/georeferencing.md): suma run on KITTI 0048 (OXTS fixes; --gnss-factors
# auto: the post-run path, which suma export reproduces; the online factors are tested on a simulated
# drive below, because 0048's fixes are its ground truth), suma export from the finished run, the independent readers (laspy, pyproj, geographiclib: tools/install-geo-readers.sh
# BUILD_DIR; skipped without them, failed with CI=true), and the refusals. Included from tests/cli.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_geo_run ${CMAKE_CURRENT_BINARY_DIR}/georef0048)
set(_geo_drive ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0048_sync)
add_test(NAME georef.run_kitti_0048
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "rm -rf ${_geo_run} ${_geo_run}_export && ${SUMA_BIN} run ${_geo_drive} --out ${_geo_run} --gnss-factors auto && \
for f in gnss_fixes.csv georef.json map.las map_enu.ply trajectory.geojson trajectory.kml poses_utm_tum.txt poses_enu_tum.txt gnss_residuals.csv; do test -s ${_geo_run}/$f || { echo missing $f; exit 1; }; done && \
grep -q '\"epsg\": 32632' ${_geo_run}/georef.json && grep -q '\"georeference\": \"georeferenced: EPSG:32632' ${_geo_run}/report.json && \
${SUMA_BIN} export ${_geo_run} --out ${_geo_run}_export && cmp -i 94 ${_geo_run}/map.las ${_geo_run}_export/map.las && \
for f in map_enu.ply trajectory.geojson poses_utm_tum.txt gnss_residuals.csv; do cmp ${_geo_run}/$f ${_geo_run}_export/$f || exit 1; done && \
grep -v '\"map_las_points\"' ${_geo_run}/georef.json > ${_geo_run}/a.json && grep -v '\"map_las_points\"' ${_geo_run}_export/georef.json > ${_geo_run}/b.json && \
cmp ${_geo_run}/a.json ${_geo_run}/b.json && echo georef-run-ok")
set_tests_properties(georef.run_kitti_0048 PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data FIXTURES_SETUP georef0048
  ENVIRONMENT "${_env}"
  PASS_REGULAR_EXPRESSION "georeferenced: EPSG:32632 \\(UTM 32N\\), 21 of 22 fixes used.*no GNSS factors \\(the rigid transform explains the fixes\\).*georef-run-ok"
  FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")

# map.las, trajectory.geojson / .kml read by independent libraries; accuracy against the OXTS fixes in
# geodetic coordinates (GeographicLib geodesics): horizontal RMS under 0.5 m.
add_test(NAME georef.independent_readers_0048
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/geo/check_georef_outputs.py ${_geo_run}
                 ${CMAKE_BINARY_DIR}/venv-geo --expect-epsg 32632 --max-fix-rms 0.5 --max-fix-max 1.0
                 --report ${_geo_run}/accuracy.json)
set_tests_properties(georef.independent_readers_0048 PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "georef-outputs-ok" SKIP_REGULAR_EXPRESSION "SKIPPED: ")

# GNSS factors forced on: the map moves with each scan's correction; the independent check applies
# the same corrections (poses_gnss_tum.txt against poses_tum.txt) to map.ply and must find map.las.
add_test(NAME georef.export_gnss_factors_on_0048
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "rm -rf ${_geo_run}_factors && mkdir -p ${_geo_run}_factors && cp ${_geo_run}/poses_tum.txt ${_geo_run}/map.ply ${_geo_run}/stats.csv ${_geo_run}/gnss_fixes.csv ${_geo_run}_factors/ && \
${SUMA_BIN} export ${_geo_run}_factors --gnss-factors on && test -s ${_geo_run}_factors/poses_gnss_tum.txt && \
grep -q 'gnss_factors.: .*enabled.: true' ${_geo_run}_factors/georef.json && \
${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/geo/check_georef_outputs.py ${_geo_run}_factors ${CMAKE_BINARY_DIR}/venv-geo --expect-epsg 32632 --max-fix-rms 0.5")
set_tests_properties(georef.export_gnss_factors_on_0048 PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "GNSS factors: 21 .*georef-outputs-ok" SKIP_REGULAR_EXPRESSION "SKIPPED: ")
add_test(NAME georef.export_bad_gnss_factors_value COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "${SUMA_BIN} export ${_geo_run} --gnss-factors maybe 2>&1; test $? -eq 2")
set_tests_properties(georef.export_bad_gnss_factors_value PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "--gnss-factors expects auto, on or off, got 'maybe'")

# Refusals: a clear message, exit 1, nothing written that claims a CRS.
add_test(NAME georef.export_origin_out_of_range
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "${SUMA_BIN} export ${_geo_run} --out ${_geo_run}_bad_origin --geo-origin 95,8.4,110 2>&1; test $? -eq 1 && test ! -e ${_geo_run}_bad_origin/georef.json")
set_tests_properties(georef.export_origin_out_of_range PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "geo origin: latitude 95.0+ is outside \\[-90, 90\\] degrees")
add_test(NAME georef.export_all_invalid
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "awk -F, 'BEGIN{OFS=\",\"} /^time_s/{print; next} /^#/{print; next} {$7=0; print}' ${_geo_run}/gnss_fixes.csv > ${_geo_run}/invalid.csv && \
${SUMA_BIN} export ${_geo_run} --out ${_geo_run}_invalid --fixes ${_geo_run}/invalid.csv 2>&1; test $? -eq 1 && test ! -e ${_geo_run}_invalid/map.las")
set_tests_properties(georef.export_all_invalid PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "none of the 22 GNSS fixes is usable \\(rejected: 22 quality 0 \\(no fix\\)\\)")
# Without roll and pitch the 17 m straight drive cannot fix the rotation about its line.
add_test(NAME georef.export_collinear_without_attitude
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "cut -d, -f1-10 ${_geo_run}/gnss_fixes.csv > ${_geo_run}/no_attitude.csv && \
${SUMA_BIN} export ${_geo_run} --out ${_geo_run}_line --fixes ${_geo_run}/no_attitude.csv 2>&1; test $? -eq 1 && test ! -e ${_geo_run}_line/map.las")
set_tests_properties(georef.export_collinear_without_attitude PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "lie on a line.*rotation about the line is unobservable")
add_test(NAME georef.export_too_few
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "head -5 ${_geo_run}/gnss_fixes.csv > ${_geo_run}/few.csv && \
${SUMA_BIN} export ${_geo_run} --out ${_geo_run}_few --fixes ${_geo_run}/few.csv 2>&1; test $? -eq 1")
set_tests_properties(georef.export_too_few PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "3 usable GNSS fixes within the trajectory, at least 4 needed")
add_test(NAME georef.export_needs_a_run COMMAND sh -c "${SUMA_BIN} export /nonexistent 2>&1; test $? -eq 1")
set_tests_properties(georef.export_needs_a_run PROPERTIES PASS_REGULAR_EXPRESSION "poses_tum.txt.*is this the output directory of suma run")

# An input without fixes: the run completes, says so once, and writes no georeferenced file.
set(_geo_none ${CMAKE_CURRENT_BINARY_DIR}/georef0052)
add_test(NAME georef.run_without_fixes
         COMMAND ${SUMA_NEEDS_DATA} ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0052_sync sh -c "rm -rf ${_geo_none} && ${SUMA_BIN} run ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0052_sync --out ${_geo_none} --max-scans 3 && \
test ! -e ${_geo_none}/map.las && test ! -e ${_geo_none}/georef.json && test $(grep -c 'not georeferenced' ${_geo_none}/report.json) -eq 1 && echo no-fixes-ok")
set_tests_properties(georef.run_without_fixes PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED kitti_data
  PASS_REGULAR_EXPRESSION "not georeferenced: the input has no GNSS fixes.*no-fixes-ok")

# A simulated drive (exact truth) with 1.5 m GNSS noise and 5 % multipath jumps of 10-30 m: every
# multipath fix rejected, the georeferenced trajectory within 1 m of the truth in UTM (PROJ's UTM of
# the simulator's ENU truth; tests/geo/sim_truth_check.py). 150 scans at 12 m/s: 180 m with turns.
set(_geo_sim ${CMAKE_CURRENT_BINARY_DIR}/georef_sim)
add_test(NAME georef.sim_drive_with_multipath
         COMMAND sh -c "rm -rf ${_geo_sim} && ${SUMA_BIN} sim --out ${_geo_sim} --scans 150 --speed 12 --gnss-noise 1.5 --gnss-bias 0 --gnss-outliers 0.05 && \
${SUMA_BIN} run ${_geo_sim}/sequences/00 --out ${_geo_sim}/run && \
${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/geo/sim_truth_check.py ${_geo_sim}/run ${_geo_sim} ${CMAKE_BINARY_DIR}/venv-geo --max-rms 1.0 --outliers ${_geo_sim}/gnss_outliers.txt --all-multipath-rejected 1")
set_tests_properties(georef.sim_drive_with_multipath PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900
  PASS_REGULAR_EXPRESSION "sim-truth-ok" SKIP_REGULAR_EXPRESSION "SKIPPED: "
  FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")

# Online GNSS factors (the default when the input has fixes; decisions 84-88, 110) on a simulated
# drive: with its good odometry the default finds no drift and puts no prior in the graph (the
# summary says so); forced in (--gnss-odometry-sigma) they bend the poses (georef.json says
# "online": true; report.json names them), two runs give the same poses (the deterministic
# schedule), and --no-gnss-factors gives exactly the poses of the same input without its gnss.csv
# (a copy of the sequence without the file two levels above it).
set(_geo_online ${CMAKE_CURRENT_BINARY_DIR}/georef_online)
add_test(NAME georef.online_factors_and_no_gnss_factors
         COMMAND sh -c "rm -rf ${_geo_online} && ${SUMA_BIN} sim --out ${_geo_online}/sim --scans 150 --speed 12 --gnss-noise 1.5 --gnss-bias 0 --gnss-outliers 0.05 && \
mkdir -p ${_geo_online}/nofix/sequences && cp -r ${_geo_online}/sim/sequences/00 ${_geo_online}/nofix/sequences/ && \
${SUMA_BIN} run ${_geo_online}/sim/sequences/00 --out ${_geo_online}/default && \
${SUMA_BIN} run ${_geo_online}/sim/sequences/00 --out ${_geo_online}/online --gnss-odometry-sigma 0.02 && \
${SUMA_BIN} run ${_geo_online}/sim/sequences/00 --out ${_geo_online}/online2 --gnss-odometry-sigma 0.02 && \
${SUMA_BIN} run ${_geo_online}/sim/sequences/00 --out ${_geo_online}/off --no-gnss-factors && \
${SUMA_BIN} run ${_geo_online}/nofix/sequences/00 --out ${_geo_online}/nofix_run && \
grep -q '.online.: true' ${_geo_online}/default/georef.json && grep -q 'online GNSS factors: no priors in the pose graph (frame from scan [0-9]*, [0-9]* updates.*no drift found' ${_geo_online}/default/report.json && \
grep -q '.online.: true' ${_geo_online}/online/georef.json && grep -q 'online GNSS factors: [0-9]* of' ${_geo_online}/online/report.json && \
cmp ${_geo_online}/online/poses_kitti.txt ${_geo_online}/online2/poses_kitti.txt && \
cmp ${_geo_online}/off/poses_kitti.txt ${_geo_online}/nofix_run/poses_kitti.txt && \
! cmp -s ${_geo_online}/online/poses_kitti.txt ${_geo_online}/off/poses_kitti.txt && \
test ! -e ${_geo_online}/nofix_run/georef.json && grep -q -e '--gnss-factors off' ${_geo_online}/off/georef.json && echo online-factors-ok")
set_tests_properties(georef.online_factors_and_no_gnss_factors PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 900
  PASS_REGULAR_EXPRESSION "online-factors-ok" FAIL_REGULAR_EXPRESSION "\\[vulkan (error|warning)\\]")
# --gnss-odometry-sigma (decision 110): one parser for suma run, suma graph and suma odometry; a
# non-positive value is a usage error (exit 2) naming the option, before anything starts.
foreach(_cmd "run /nonexistent --out /tmp/suma_bad_sigma" "graph --journal /tmp/suma_bad_sigma.jnl"
             "odometry --out /tmp/suma_bad_sigma")
  string(REGEX MATCH "^[a-z]+" _name "${_cmd}")
  add_test(NAME georef.${_name}_bad_gnss_odometry_sigma
           COMMAND sh -c "${SUMA_BIN} ${_cmd} --gnss-odometry-sigma -1 2>&1; test $? -eq 2")
  set_tests_properties(georef.${_name}_bad_gnss_odometry_sigma PROPERTIES
    PASS_REGULAR_EXPRESSION "--gnss-odometry-sigma expects a positive number of metres")
endforeach()
add_test(NAME georef.run_bad_gnss_factors_value COMMAND sh -c "${SUMA_BIN} run /nonexistent --out /tmp/x --gnss-factors maybe 2>&1; test $? -eq 2")
set_tests_properties(georef.run_bad_gnss_factors_value PROPERTIES
  PASS_REGULAR_EXPRESSION "--gnss-factors expects online, auto, on or off, got 'maybe'")

# The viewer on a georeferenced run's map.las (decision 107): the LAS map (UTM) with the UTM poses,
# every surfel of map.ply, the trajectory where the UTM poses project (the picture check of the
# viewer's tests, on poses_utm_tum.txt less the origin the camera file names).
add_test(NAME georef.viewer_map_las_0048
         COMMAND ${SUMA_NEEDS_DATA} ${_geo_drive} sh -c "\
$<TARGET_FILE:suma-view> render ${_geo_run} --map las --out ${_geo_run}/las_view.png > ${_geo_run}/las_view.log && \
$<TARGET_FILE:suma-view> render ${_geo_run} --map ply --out ${_geo_run}/ply_view.png > ${_geo_run}/ply_view.log && \
cat ${_geo_run}/las_view.log ${_geo_run}/ply_view.log && \
las=$(sed -n 's/.* of \\([0-9]*\\) surfels of map.las.*/\\1/p' ${_geo_run}/las_view.log) && \
ply=$(sed -n 's/.* of \\([0-9]*\\) surfels of map.ply.*/\\1/p' ${_geo_run}/ply_view.log) && \
test -n \"$las\" && test \"$las\" = \"$ply\" && \
${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/viewer/check_picture.py ${_geo_run} ${_geo_run}/las_view.png && echo viewer-las-ok")
set_tests_properties(georef.viewer_map_las_0048 PROPERTIES SKIP_RETURN_CODE 77 FIXTURES_REQUIRED georef0048
  PASS_REGULAR_EXPRESSION "frame UTM less.*picture-ok.*viewer-las-ok")
