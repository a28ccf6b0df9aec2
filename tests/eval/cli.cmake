# `suma eval` as a user runs it: exit codes, messages, modes, outputs. Included from tests/CMakeLists.txt.
if(NOT SUMA_TEST_DATA_DIR)
  set(SUMA_TEST_DATA_DIR ${CMAKE_BINARY_DIR}/testdata)
endif()
set(_eval_bin $<TARGET_FILE:suma>)
set(_eval_dir ${CMAKE_CURRENT_BINARY_DIR}/eval_cli)
set(_kitti00 ${SUMA_TEST_DATA_DIR}/kitti_odometry_poses/00.txt)

# Small inputs, written at configure time: a 60 m straight line (61 poses 1 m apart, KITTI and TUM),
# a shorter copy, one with a NaN, one with a bad rotation.
set(_line "")
set(_tum "")
foreach(i RANGE 60)
  string(APPEND _line "1 0 0 ${i} 0 1 0 0 0 0 1 0\n")
  string(APPEND _tum "${i}.0 ${i} 0 0 0 0 0 1\n")
endforeach()
file(WRITE ${_eval_dir}/line.txt "${_line}")
file(WRITE ${_eval_dir}/line.tum "${_tum}")
file(WRITE ${_eval_dir}/three.txt "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n")
file(WRITE ${_eval_dir}/nan.txt "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 nan 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n")
file(WRITE ${_eval_dir}/rot.txt "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n2 0 0 2 0 1 0 0 0 0 1 0\n")

function(suma_eval_test name)
  cmake_parse_arguments(ARG "" "EXIT;PASS;NEEDS" "ARGS" ${ARGN})
  set(needs "")
  if(ARG_NEEDS)  # a file of the unpacked data: skipped without it (failed with CI=true)
    set(needs ${SUMA_NEEDS_DATA} ${ARG_NEEDS})
  endif()
  add_test(NAME eval.cli_${name}
           COMMAND ${needs} sh -c "\"$0\" eval \"$@\" 2>&1; rc=$?; echo \"exit code $rc\"; test $rc -eq ${ARG_EXIT}"
                   ${_eval_bin} ${ARG_ARGS})
  set_tests_properties(eval.cli_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${ARG_PASS}" SKIP_RETURN_CODE 77)
endfunction()

suma_eval_test(help EXIT 0 ARGS --help PASS "usage: suma eval EST GT")
suma_eval_test(unknown_option EXIT 2 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt --algin se3
               PASS "unknown option --algin")
suma_eval_test(one_input EXIT 2 ARGS ${_eval_dir}/line.txt PASS "expected EST and GT")
suma_eval_test(bad_lengths EXIT 2 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt --lengths 10,x
               PASS "option --lengths expects numbers separated by commas, got 'x' in '10,x'")
suma_eval_test(negative_length EXIT 2 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt --lengths 10,-5
               PASS "--lengths: every length must be positive .*got '10,-5'")
suma_eval_test(bad_max_dt EXIT 2 ARGS ${_eval_dir}/line.tum ${_eval_dir}/line.tum --max-dt 0.1s
               PASS "option --max-dt expects a number, got '0.1s'")
suma_eval_test(negative_max_dt EXIT 2 ARGS ${_eval_dir}/line.tum ${_eval_dir}/line.tum --max-dt=-1
               PASS "option --max-dt expects a non-negative number, got '-1'")
suma_eval_test(bad_align EXIT 2 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt --align affine PASS "--align: unknown")
suma_eval_test(length_mismatch EXIT 1 ARGS ${_eval_dir}/three.txt ${_eval_dir}/line.txt
               PASS "three.txt: 3 poses, but the ground truth [^ ]*line.txt has 61")
suma_eval_test(nan EXIT 1 ARGS ${_eval_dir}/nan.txt ${_eval_dir}/three.txt PASS "nan.txt \\(frame 1\\): line 2: value 4 'nan' is NaN")
suma_eval_test(bad_rotation EXIT 1 ARGS ${_eval_dir}/rot.txt ${_eval_dir}/three.txt PASS "rot.txt \\(frame 2\\): line 3: the 3x3 part is not a rotation")
suma_eval_test(missing EXIT 1 ARGS /nonexistent/est.txt ${_eval_dir}/three.txt PASS "/nonexistent/est.txt: cannot open")
suma_eval_test(mixed_formats EXIT 1 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.tum PASS "looks like kitti but the ground truth")
# 60 m: the devkit lengths do not fit (n/a, not 0); --short does: 10 m from every frame, 50 segments.
suma_eval_test(too_short_for_devkit EXIT 0 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt
               PASS "all +0 +n/a +n/a.*no segment fits")
suma_eval_test(short_mode EXIT 0 ARGS ${_eval_dir}/line.txt ${_eval_dir}/line.txt --short
               PASS "lengths 10,20,30,40,50 m, a segment starting every 1 frame.* 10 +50 +0.0000 +0.0000")
suma_eval_test(tum EXIT 0 ARGS ${_eval_dir}/line.tum ${_eval_dir}/line.tum --lengths 20 --step 5 --align sim3
               PASS "paired: +61 poses by timestamp.* 20 +8 +0.0000")
# The real sequence 00 against itself, with JSON and plot (data from the kitti_data fixture).
suma_eval_test(kitti00_self EXIT 0 NEEDS ${_kitti00} ARGS ${_kitti00} ${_kitti00} --json ${_eval_dir}/00.json --plot ${_eval_dir}/00.svg
               PASS "all +[0-9]+ +0.0000 +0.0000.*rmse 0.0000 m.*wrote JSON report.*wrote plot")
set_tests_properties(eval.cli_kitti00_self PROPERTIES FIXTURES_REQUIRED kitti_data)
