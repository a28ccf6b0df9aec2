# The viewer (modules/viewer, suma-view) and the pictures and report.html every `suma run` leaves.
set(SUMA_BIN $<TARGET_FILE:suma>)
set(VIEW_BIN $<TARGET_FILE:suma-view>)
set(_vdir ${CMAKE_CURRENT_BINARY_DIR}/drive)

suma_add_test(test_viewer SOURCES test_viewer.cpp LIBS suma::viewer suma::eval suma::ipc)

# A short simulated drive (20 VLP-16 scans, ~5 s) run once for the tests below.
add_test(NAME viewer.sim_run
         COMMAND sh -c "rm -rf ${_vdir} && ${SUMA_BIN} sim --out ${_vdir} --scans 20 --sensor vlp16 > /dev/null && \
${SUMA_BIN} run ${_vdir}/sequences/00 --out ${_vdir}/run --sensor vlp16 && \
for f in map_view.png map_view.json report.html trajectory.svg trajectory_error.svg timing.svg; do \
test -s ${_vdir}/run/$f || { echo missing $f; exit 1; }; done && echo viewer-run-ok")
set_tests_properties(viewer.sim_run PROPERTIES FIXTURES_SETUP viewer_run PASS_REGULAR_EXPRESSION "viewer-run-ok"
  FAIL_REGULAR_EXPRESSION "no perspective picture")

# The offscreen picture: not empty, the trajectory's colour where its poses project, nowhere else.
add_test(NAME viewer.picture COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_picture.py ${_vdir}/run)
set_tests_properties(viewer.picture PROPERTIES FIXTURES_REQUIRED viewer_run PASS_REGULAR_EXPRESSION "picture-ok")

# report.html in headless chromium: it renders, its five images load, the screenshot is not blank.
add_test(NAME viewer.report_html_browser
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_html.py ${_vdir}/run 5)
set_tests_properties(viewer.report_html_browser PROPERTIES FIXTURES_REQUIRED viewer_run
  PASS_REGULAR_EXPRESSION "report-html-ok")

# The window under Xvfb: frames drawn, a real key press (xdotool) handled, closed by SIGTERM.
add_test(NAME viewer.window_xvfb
         COMMAND xvfb-run -a sh ${CMAKE_CURRENT_SOURCE_DIR}/window_xvfb.sh ${VIEW_BIN} ${_vdir}/run)
set_tests_properties(viewer.window_xvfb PROPERTIES FIXTURES_REQUIRED viewer_run TIMEOUT 120
  PASS_REGULAR_EXPRESSION "window-ok")

# The core links no window system: `suma` has none of the GUI toolkits in its closure and no
# OpenGL / EGL / X11 / MRPT GUI library of its own (the X11 / EGL that mrpt-maps -> mrpt-opengl
# bring, decision 69, are not NEEDED by suma itself); suma-view has them (so the check can fail).
add_test(NAME viewer.core_links_no_window_system
         COMMAND sh -c "ldd ${SUMA_BIN} > ldd_suma.txt && ldd ${VIEW_BIN} > ldd_view.txt && \
! grep -E 'libmrpt-gui|libmrpt-nanogui|libglfw|libwx_|libQt5|libgtk|libglut|libGL\\.so|libwayland' ldd_suma.txt && \
readelf -d ${SUMA_BIN} > needed_suma.txt && \
! grep -E 'NEEDED.*(libmrpt-opengl|libmrpt-gui|libEGL|libGL|libX11|libglfw)' needed_suma.txt && \
grep -q libmrpt-gui ldd_view.txt && grep -q libglfw ldd_view.txt && echo core-clean")
set_tests_properties(viewer.core_links_no_window_system PROPERTIES PASS_REGULAR_EXPRESSION "core-clean")

# Without suma-view the run still succeeds; report.html says why it has no perspective picture.
add_test(NAME viewer.run_without_viewer
         COMMAND sh -c "rm -rf ${_vdir}/run_noview && SUMA_VIEW_BIN=/nonexistent/suma-view ${SUMA_BIN} run \
${_vdir}/sequences/00 --out ${_vdir}/run_noview --sensor vlp16 --no-loops > /dev/null && \
test ! -e ${_vdir}/run_noview/map_view.png && \
grep -q 'no perspective picture: /nonexistent/suma-view not found' ${_vdir}/run_noview/report.html && echo noview-ok")
set_tests_properties(viewer.run_without_viewer PROPERTIES FIXTURES_REQUIRED viewer_run
  PASS_REGULAR_EXPRESSION "noview-ok")

# Bad input: a clear error naming the file, exit status 1; usage errors 2.
add_test(NAME viewer.bad_run_dir COMMAND sh -c "${VIEW_BIN} render ${CMAKE_CURRENT_BINARY_DIR} 2>&1; test $? -eq 1")
set_tests_properties(viewer.bad_run_dir PROPERTIES PASS_REGULAR_EXPRESSION "map.ply.*cannot open")
add_test(NAME viewer.bad_size COMMAND sh -c "${VIEW_BIN} render ${_vdir}/run --size 12 2>&1; test $? -eq 2")
set_tests_properties(viewer.bad_size PROPERTIES PASS_REGULAR_EXPRESSION "option --size expects WxH")
add_test(NAME viewer.help_lists_keys COMMAND sh -c "${SUMA_BIN} view --help")
set_tests_properties(viewer.help_lists_keys PROPERTIES PASS_REGULAR_EXPRESSION "f  camera: follow")

# `suma view ...` hands over to suma-view (found beside suma).
add_test(NAME viewer.suma_view_runs_suma_view
         COMMAND sh -c "rm -f ${_vdir}/via_suma.png && ${SUMA_BIN} view render ${_vdir}/run --out ${_vdir}/via_suma.png \
--size 320x200 --colour age && test -s ${_vdir}/via_suma.png && test -s ${_vdir}/via_suma.json && echo exec-ok")
set_tests_properties(viewer.suma_view_runs_suma_view PROPERTIES FIXTURES_REQUIRED viewer_run
  PASS_REGULAR_EXPRESSION "suma-view render: .*320x200.*exec-ok")

# Live: a recorded stream (an LCM log of poses, status and a correction, written from the drive's
# poses) replayed into `suma-view live` under Xvfb: every pose received, frames drawn, a real key.
add_executable(write_pose_log write_pose_log.cpp)
target_link_libraries(write_pose_log PRIVATE suma::ipc suma::io)
target_include_directories(write_pose_log PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
suma_set_warnings(write_pose_log)
add_test(NAME viewer.live_from_lcm_log
         COMMAND sh -c "$<TARGET_FILE:write_pose_log> ${_vdir}/run ${_vdir}/stream.lcmlog && \
xvfb-run -a ${VIEW_BIN} live --lcm 'file://${_vdir}/stream.lcmlog?speed=0' --run ${_vdir}/run --keys cq 2>&1")
set_tests_properties(viewer.live_from_lcm_log PROPERTIES FIXTURES_REQUIRED viewer_run TIMEOUT 120
  PASS_REGULAR_EXPRESSION "suma-view live: [1-9][0-9]* frames drawn, 20 poses, 1 corrections \\(revision 1\\), 7 map messages \\(1400 points\\), 2 loop edges, 2 status messages, 0 bad messages, 1 keys, closed \\(quit key\\)"
  FAIL_REGULAR_EXPRESSION "[Ee]xception|error")

# suma run --view: the viewer fed over udpm (in a private network namespace) under Xvfb; the poses
# byte-identical to the run without --view.
add_test(NAME viewer.run_view_same_poses
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_view.sh ${SUMA_BIN} ${_vdir}/sequences/00 ${_vdir}/run_view)
set_tests_properties(viewer.run_view_same_poses PROPERTIES FIXTURES_REQUIRED viewer_run TIMEOUT 180
  PASS_REGULAR_EXPRESSION "run-view-ok" SKIP_RETURN_CODE 77)
