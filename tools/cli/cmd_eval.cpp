// suma eval: an estimated trajectory against its ground truth (KITTI metric, ATE, end drift).
#include <fstream>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/report.hpp"
#include "suma/eval/svg_plot.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma eval EST GT [options]

Evaluates the estimated trajectory EST against the ground truth GT: the KITTI odometry metric
(relative errors over 100..800 m segments, as the devkit), the ATE after alignment, and the
end-point drift. Metric definitions: docs/eval.md.

EST and GT are both KITTI pose files (12 values a line; paired line by line, equal lengths) or both
TUM files (timestamp x y z qx qy qz qw; each GT pose is paired with the nearest EST timestamp).

  --format F      kitti or tum (default: detected from the number of values on the first line)
  --short         short-drive segments: 10,20,30,40,50 m starting at every frame
  --lengths L,..  segment lengths in metres (default 100,200,...,800)
  --step N        a segment starts at every N-th frame (default 10, with --short 1)
  --align A       ATE alignment by positions: se3 (default, rigid), sim3 (with scale) or none
  --max-dt S      TUM: largest time difference of a pair in seconds (default 0.01)
  --json FILE     also write the report as JSON
  --plot FILE     also write a top view of both trajectories (SVG; estimate aligned as for the ATE)
  --plot-plane P  axes of the top view: auto (default), xy, xz or yz
)";

std::vector<double> lengths(const Args& args, std::vector<double> fallback) {
  const auto l = args.doubleList("--lengths");
  if (!l) return fallback;
  for (double v : *l) {
    if (!(v > 0.0)) {
      throw UsageError("--lengths: every length must be positive (metres, e.g. --lengths 10,20,50), got '" +
                       args.value("--lengths", "") + "'");
    }
  }
  return *l;
}

double maxDt(const Args& args) {
  const double dt = args.doubleValue("--max-dt", 0.01);
  if (dt < 0.0)
    throw UsageError("option --max-dt expects a non-negative number, got '" + *args.value("--max-dt") + "'");
  return dt;
}

eval::EvalOptions evalOptions(const Args& args) {
  eval::EvalOptions o;
  if (args.flag("--short")) o.segments = eval::SegmentOptions::shortDrives();
  o.segments.lengths_m = lengths(args, o.segments.lengths_m);
  const int step = args.intValue("--step", static_cast<int>(o.segments.step));
  if (step < 1) throw UsageError("--step must be at least 1, got " + std::to_string(step));
  o.segments.step = static_cast<std::size_t>(step);
  try {
    o.alignment = eval::parseAlignment(args.value("--align", "se3"));
  } catch (const ConfigError& e) {
    throw UsageError(std::string("--align: ") + e.what());
  }
  return o;
}

io::TrajectoryFormat formatOf(const Args& args, const std::string& est, const std::string& gt) {
  if (const auto f = args.value("--format")) {
    if (*f != "kitti" && *f != "tum") throw UsageError("--format must be kitti or tum, got '" + *f + "'");
    return io::parseFormatName(*f, "--format");
  }
  const io::TrajectoryFormat fe = io::detectTrajectoryFormat(est), fg = io::detectTrajectoryFormat(gt);
  if (fe != fg) {
    throw InputError(est, InputError::kNoFrame,
                     "looks like " + io::formatName(fe) + " but the ground truth " + gt + " looks like " +
                         io::formatName(fg) + ": give both in one format (or --format)");
  }
  return fe;
}

void writeText(const std::string& path, const std::string& text, const char* what) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw InputError(path, InputError::kNoFrame, std::string("cannot write the ") + what);
  std::cout << "wrote " << what << " " << path << "\n";
}

void writePlot(const std::string& path, const eval::PairedTrajectories& paired,
               const eval::EvalReport& report, eval::PlotPlane plane) {
  eval::PlotInput in;
  in.gt = eval::positions(paired.gt);
  for (const auto& p : eval::positions(paired.est)) in.est.push_back(report.ate.est_to_gt.apply(p));
  in.gt_label = "ground truth: " + paired.gt_name;
  in.est_label =
      "estimate: " + paired.est_name + " (aligned " + eval::alignmentName(report.ate.alignment) + ")";
  in.title = "suma eval: top view";
  eval::writeSvgPlot(path, in, plane);
  std::cout << "wrote plot " << path << "\n";
}

eval::PlotPlane plotPlane(const Args& args) {
  try {
    return eval::parsePlotPlane(args.value("--plot-plane", "auto"));
  } catch (const ConfigError& e) {
    throw UsageError(std::string("--plot-plane: ") + e.what());
  }
}

}  // namespace

int cmdEval(const std::vector<std::string>& argv) {
  Args args(argv,
            {"--format", "--lengths", "--step", "--align", "--max-dt", "--json", "--plot", "--plot-plane"},
            {"--short", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 2) throw UsageError("expected EST and GT (see --help)");
  const std::string& est_path = args.positionals()[0];
  const std::string& gt_path = args.positionals()[1];
  const eval::EvalOptions options = evalOptions(args);
  const double max_dt = maxDt(args);
  const eval::PlotPlane plane = plotPlane(args);
  const io::TrajectoryFormat format = formatOf(args, est_path, gt_path);

  const Trajectory est = io::readTrajectory(est_path, format), gt = io::readTrajectory(gt_path, format);
  const eval::PairedTrajectories paired = format == io::TrajectoryFormat::kKitti
                                              ? eval::pairByIndex(est, gt, est_path, gt_path)
                                              : eval::pairByTimestamp(est, gt, est_path, gt_path, max_dt);
  eval::EvalReport report = eval::evaluate(paired, options);
  report.format = io::formatName(format);

  std::cout << eval::formatTable(report);
  if (const auto json = args.value("--json")) writeText(*json, eval::formatJson(report), "JSON report");
  if (const auto plot = args.value("--plot")) writePlot(*plot, paired, report, plane);
  return 0;
}

}  // namespace suma::cli
