# `suma convert` (KITTI / rawlog -> MRPT rawlog): included from tests/cli/CMakeLists.txt, which sets
# SUMA_BIN; SUMA_TEST_DATA_DIR comes from tests/CMakeLists.txt.
set(_convert_dir ${CMAKE_CURRENT_BINARY_DIR}/convert)
set(_drive_0048 ${SUMA_TEST_DATA_DIR}/2011_09_26/2011_09_26_drive_0048_sync)
set(_mrpt_datasets /usr/share/mrpt/datasets)
file(MAKE_DIRECTORY ${_convert_dir})

add_test(NAME cli.convert_help COMMAND ${SUMA_BIN} convert --help)
set_tests_properties(cli.convert_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: suma convert INPUT --out")

# KITTI raw drive -> rawlog (22 scans, 22 OXTS fixes), then that rawlog read back and converted again.
# Without the data it skips (exit 77), with CI=true it fails, like the GoogleTest data tests.
add_test(NAME cli.convert_kitti_raw
         COMMAND sh -c "if [ ! -d '${_drive_0048}' ]; then echo 'KITTI drive 0048 not unpacked'; \
[ \"$CI\" = true ] && exit 1; exit 77; fi; \
exec '${SUMA_BIN}' convert '${_drive_0048}' --out '${_convert_dir}/drive_0048.rawlog' --force")
set_tests_properties(cli.convert_kitti_raw PROPERTIES
  FIXTURES_REQUIRED kitti_data FIXTURES_SETUP converted_0048 SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "scans: +22 written.*gnss: +22 fixes written.*drive_0048\\.rawlog \\([0-9.]+ MiB\\)")

add_test(NAME cli.convert_rawlog_back
         COMMAND sh -c "[ -f '${_convert_dir}/drive_0048.rawlog' ] || exit 77; \
exec '${SUMA_BIN}' convert '${_convert_dir}/drive_0048.rawlog' --out '${_convert_dir}/drive_0048_again.rawlog' \
--force --sensor-label velodyne")
set_tests_properties(cli.convert_rawlog_back PROPERTIES FIXTURES_REQUIRED converted_0048 SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "MRPT rawlog .*22 scans, 22 GNSS fixes.*scans: +22 written")

# A real VLP-16 recording (Debian's mrpt-common): CObservationVelodyneScan -> CObservationPointCloud.
if(EXISTS ${_mrpt_datasets}/test_velodyne_VLP16.rawlog)
  add_test(NAME cli.convert_vlp16_rawlog
           COMMAND ${SUMA_BIN} convert ${_mrpt_datasets}/test_velodyne_VLP16.rawlog
                   --out ${_convert_dir}/vlp16.rawlog --force)
  set_tests_properties(cli.convert_vlp16_rawlog PROPERTIES
    PASS_REGULAR_EXPRESSION "scans: +1 written \\(sensor label 'Velodyne1_SCAN'\\)")

  # An existing output is kept unless --force.
  file(WRITE ${_convert_dir}/existing.rawlog "keep me")
  add_test(NAME cli.convert_refuses_overwrite
           COMMAND sh -c "'${SUMA_BIN}' convert '${_mrpt_datasets}/test_velodyne_VLP16.rawlog' \
--out '${_convert_dir}/existing.rawlog' 2>&1; test $? -ne 0 && grep -q 'keep me' '${_convert_dir}/existing.rawlog'")
  set_tests_properties(cli.convert_refuses_overwrite PROPERTIES PASS_REGULAR_EXPRESSION "exists; use --force")
endif()

# Bad input: non-zero exit and a message naming the file.
if(EXISTS ${_mrpt_datasets}/test_rtk_path.rawlog)
  add_test(NAME cli.convert_no_lidar
           COMMAND sh -c "'${SUMA_BIN}' convert '${_mrpt_datasets}/test_rtk_path.rawlog' \
--out '${_convert_dir}/rtk.rawlog' --force 2>&1; test $? -eq 1")
  set_tests_properties(cli.convert_no_lidar PROPERTIES
    PASS_REGULAR_EXPRESSION "test_rtk_path\\.rawlog: no LiDAR observations.*CObservationGPS x691")
endif()

file(WRITE ${_convert_dir}/garbage.rawlog "this is not a rawlog")
add_test(NAME cli.convert_corrupt_input
         COMMAND ${SUMA_BIN} convert ${_convert_dir}/garbage.rawlog --out ${_convert_dir}/garbage_out.rawlog --force)
set_tests_properties(cli.convert_corrupt_input PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.convert_missing_input
         COMMAND ${SUMA_BIN} convert /nonexistent/drive --out ${_convert_dir}/missing.rawlog)
set_tests_properties(cli.convert_missing_input PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.convert_needs_out COMMAND ${SUMA_BIN} convert ${_drive_0048})
set_tests_properties(cli.convert_needs_out PROPERTIES WILL_FAIL TRUE)

add_test(NAME cli.convert_unknown_option
         COMMAND ${SUMA_BIN} convert ${_drive_0048} --out ${_convert_dir}/x.rawlog --frobnicate)
set_tests_properties(cli.convert_unknown_option PROPERTIES WILL_FAIL TRUE)
