#include "run_report.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <spawn.h>

#include "suma/eval/ate.hpp"
#include "suma/eval/report_html.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/eval/svg_plot.hpp"
#include "suma/eval/timing_plot.hpp"

extern char** environ;

namespace suma::cli {

namespace fs = std::filesystem;

fs::path viewerBinary() {
  if (const char* env = std::getenv("SUMA_VIEW_BIN"); env && *env) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("suma-view") : self.parent_path() / "suma-view";
}

pid_t spawnLogged(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

std::string renderPerspective(const fs::path& out, double timeout_s) {
  const fs::path bin = viewerBinary();
  if (access(bin.c_str(), X_OK) != 0) return "no perspective picture: " + bin.string() + " not found";
  const std::string log = (out / "map_view.log").string();
  const pid_t pid =
      spawnLogged({bin.string(), "render", out.string(), "--out", (out / "map_view.png").string()}, log);
  if (pid < 0) return "no perspective picture: cannot start " + bin.string();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return "no perspective picture: suma-view render took more than " + std::to_string(timeout_s) + " s";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "no perspective picture: suma-view render failed (" + log + ")";
  return "";
}

void writeGroundTruthPlots(const fs::path& out, const Trajectory& trajectory,
                           const std::vector<GroundTruth>& references) {
  if (references.empty() || trajectory.size() < 2) return;
  const GroundTruth& ref = references.front();
  const std::size_t n = std::min(trajectory.size(), ref.poses.size());
  if (n < 2) return;
  const Trajectory est(trajectory.begin(), trajectory.begin() + static_cast<std::ptrdiff_t>(n));
  const Trajectory gt(ref.poses.begin(), ref.poses.begin() + static_cast<std::ptrdiff_t>(n));
  const eval::AteResult ate = eval::computeAte(est, gt, eval::Alignment::kSe3);
  eval::PlotInput plot;
  plot.gt = eval::positions(gt);
  for (const auto& p : eval::positions(est)) plot.est.push_back(ate.est_to_gt.apply(p));
  plot.gt_label = "ground truth (" + ref.name + ")";
  plot.est_label = "suma (SE(3)-aligned)";
  std::ostringstream title;
  title << std::setprecision(3) << "trajectory: ATE RMSE " << ate.rmse_m << " m over " << n << " scans";
  plot.title = title.str();
  eval::writeSvgPlot((out / "trajectory.svg").string(), plot);

  eval::TimingPlotInput err;
  err.ms = {{"position error (m)", ate.errors}};
  err.ms_label = "metres";
  err.x_label = "distance travelled (m, ground truth)";
  double d = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) d += (plot.gt[i] - plot.gt[i - 1]).norm();
    err.x.push_back(d);
  }
  if (d <= 0.0) err.x.clear();
  std::ostringstream t2;
  t2 << std::setprecision(3) << "error after SE(3) alignment over the distance travelled: RMSE " << ate.rmse_m
     << " m, max " << ate.max_m << " m";
  err.title = t2.str();
  eval::writeTimingPlot((out / "trajectory_error.svg").string(), err);
}

void writeReportHtml(const fs::path& out, const RunSummary& s, const std::vector<std::string>& notes) {
  eval::HtmlReport r;
  r.title = "suma run: " + s.input;
  auto num = [](double v, int digits) {
    std::ostringstream o;
    o << std::setprecision(digits) << v;
    return o.str();
  };
  const double median = eval::quantile(s.wall_ms, 0.5), p95 = eval::quantile(s.wall_ms, 0.95);
  std::size_t confirmed = 0, rejected = 0;
  for (const auto& e : s.loops) {
    confirmed += e.kind == loop::LoopEvent::Kind::Confirmed;
    rejected += e.kind == loop::LoopEvent::Kind::Rejected;
  }
  r.numbers = {{"input", s.input},
               {"device", s.device},
               {"scans", std::to_string(s.frames) + " (" + std::to_string(s.skipped) + " skipped, " +
                             std::to_string(s.lost) + " lost, " + std::to_string(s.recovered) +
                             " frame-to-frame, " + std::to_string(s.degenerate) + " degenerate)"},
               {"speed", num(median > 0 ? 1000.0 / median : 0.0, 3) + " Hz (median " + num(median, 3) +
                             " ms, p95 " + num(p95, 3) + " ms per scan)"},
               {"map", std::to_string(s.map_surfels) + " surfels"},
               {"loop closure", s.loops_enabled
                                    ? std::to_string(confirmed) + " confirmed, " + std::to_string(rejected) +
                                          " rejected, " + std::to_string(s.optimisations) + " optimisations"
                                    : "off"},
               {"peak memory", num(s.peak_rss_mib, 4) + " MiB"},
               {"georeference", s.georeference.empty() ? "-" : s.georeference},
               {"outputs", s.output_dir}};
  r.notes = s.warnings;
  r.notes.insert(r.notes.end(), notes.begin(), notes.end());
  r.figures = {{"perspective view", (out / "map_view.png").string(),
                "map coloured by height, trajectory red, ground truth green, confirmed loops blue, rejected "
                "candidates orange (suma-view render)"},
               {"top view", (out / "map_top.png").string(), "map grey by height, trajectory red"},
               {"time per scan", (out / "timing.svg").string(),
                "GPU stages stacked under the wall time; surfels below"},
               {"trajectory against ground truth", (out / "trajectory.svg").string(), ""},
               {"error over distance", (out / "trajectory_error.svg").string(), ""}};
  std::vector<eval::HtmlFigure> present;
  for (const auto& f : r.figures) {
    if (fs::exists(f.path) || f.title == "perspective view") present.push_back(f);
  }
  r.figures = present;
  std::ifstream json(out / "report.json");
  std::ostringstream text;
  text << json.rdbuf();
  r.report_json = text.str();
  eval::writeHtmlReport((out / "report.html").string(), r);
}

}  // namespace suma::cli
