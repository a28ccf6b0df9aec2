# The `suma` command line: thin mains over the modules.
add_executable(suma
  cli/main.cpp cli/args.cpp cli/cmd_info.cpp cli/cmd_preprocess.cpp cli/cmd_bench.cpp cli/bench_graph.cpp cli/bench_render.cpp
  cli/scan_input.cpp cli/cmd_convert.cpp cli/cmd_eval.cpp cli/cmd_run.cpp cli/run_outputs.cpp cli/cmd_sim.cpp
  cli/cmd_graph.cpp cli/cmd_driver.cpp cli/cmd_odometry.cpp cli/lcm_process.cpp cli/stop_signal.cpp cli/output_dir.cpp cli/sensor_choice.cpp cli/cmd_up.cpp
  cli/cmd_export.cpp cli/georef_export.cpp cli/run_report.cpp cli/cmd_view.cpp cli/view_stream.cpp)
target_link_libraries(suma PRIVATE suma::core suma::config suma::gpu suma::preprocess suma::io
                                   suma::ipc suma::graph suma::geo suma::sim suma::eval suma::pipeline suma::deploy)
suma_set_warnings(suma)

# `suma driver` with live sources (MRPT's Velodyne and NMEA drivers): a binary of its own beside
# `suma`, which executes it, so that `suma` does not link libmrpt-hwdrivers (docs/decisions.md 77).
add_executable(suma-hwdriver cli/hwdriver_main.cpp cli/args.cpp cli/lcm_process.cpp cli/stop_signal.cpp)
target_link_libraries(suma-hwdriver PRIVATE suma::deploy suma::hwdrivers)
suma_set_warnings(suma-hwdriver)
add_dependencies(suma suma-hwdriver)
# suma-view: the viewer, its own binary so that `suma` never links the window system (decision 69).
add_executable(suma-view viewer/main.cpp cli/args.cpp)
target_link_libraries(suma-view PRIVATE suma::core suma::viewer)
suma_set_warnings(suma-view)
