#pragma once
// What every run leaves to look at, beside the numbers: the trajectory against its ground truth and
// the error over distance (SVG), the perspective picture (rendered by the suma-view binary in a
// child process, so that `suma` links no window system: docs/decisions.md 69) and report.html.
#include <filesystem>
#include <string>
#include <vector>

#include <sys/types.h>

#include "run_outputs.hpp"
#include "suma/core/trajectory.hpp"

namespace suma::cli {

/// The suma-view binary: $SUMA_VIEW_BIN, else `suma-view` beside this executable (may not exist).
std::filesystem::path viewerBinary();
/// Starts argv[0] with `argv`, its stdout and stderr into the file `log` (posix_spawn, this
/// process's environment); the child's pid, or -1 when it could not start.
pid_t spawnLogged(const std::vector<std::string>& argv, const std::string& log);

/// Runs `suma-view render OUT` (map_view.png, map_view.json; its output in map_view.log), at
/// most `timeout_s`. Returns "" when the picture was made, otherwise why not (the run goes on).
std::string renderPerspective(const std::filesystem::path& out, double timeout_s = 120.0);

/// trajectory.svg (top view, aligned) and trajectory_error.svg (ATE per pose over the distance
/// travelled) against the first reference; nothing without one.
void writeGroundTruthPlots(const std::filesystem::path& out, const Trajectory& trajectory,
                           const std::vector<GroundTruth>& references);

/// report.html: the summary's numbers, every picture in `out` embedded, report.json whole.
void writeReportHtml(const std::filesystem::path& out, const RunSummary& summary,
                     const std::vector<std::string>& notes);

}  // namespace suma::cli
