# Trajectory evaluation: the KITTI odometry metric, ATE, end drift, reports (docs/eval.md).
suma_add_module(eval
  SOURCES
    src/segment_metric.cpp src/alignment.cpp src/ate.cpp src/drift.cpp src/association.cpp
    src/evaluate.cpp src/report_table.cpp src/report_json.cpp src/svg_plot.cpp src/svg_common.cpp src/timing_plot.cpp
    src/statistics.cpp src/report_html.cpp src/loop_truth.cpp
  PUBLIC_DEPS suma::core)
