// suma run: the SuMa pipeline over a dataset (paper steps 1-5: corrections, preprocessing, odometry,
// loop closure with the background pose graph, map update), writing poses, map and stats.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "args.hpp"
#include "commands.hpp"
#include "georef_export.hpp"
#include "gpu_options.hpp"
#include "output_dir.hpp"
#include "run_outputs.hpp"
#include "sensor_choice.hpp"
#include "stop_signal.hpp"
#include "suma/config/pipeline_yaml.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/prefetcher.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/pipeline/map_export.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "view_stream.hpp"

namespace suma::cli {

namespace {

namespace fs = std::filesystem;

const char* kHelp = R"(usage: suma run INPUT --out DIR [options]

Runs surfel-based SLAM (odometry, mapping, loop closure) over INPUT: a KITTI odometry sequence
directory, a KITTI raw drive directory, or an MRPT .rawlog. Writes to DIR:
  poses_kitti.txt       one 3x4 pose per input scan at the scan's time, velodyne frame, first scan at identity
  poses_kitti_cam0.txt  the same in the cam0 frame (KITTI devkit convention), when a calibration is known
  poses_tum.txt         timestamp x y z qx qy qz qw (a deskewed scan's pose at its sweep's middle:
                        odometry.deskew, docs/configuration.md)
  ground_truth_*.txt    the input's ground-truth references (KITTI format, velodyne frame), if any
  map.ply               surfels (position, normal, radius, stability) in the world frame
  map_top.png           top view of the map with the trajectory (red)
  stats.csv             per scan: GPU time per stage, wall time, ICP iterations, inliers, surfels, status,
                        resident memory (rss_mib), and the surfel slots each pass ran over
                        (surfels_render_model: in the blocks the model render drew; surfels_map_update;
                        surfels_compact: 0 without a compaction)
  timing.svg            per-scan wall time over the drive, the GPU stage times stacked under it, surfels below
  report.json           device, frames, median / p95 per-scan time, Hz, peak memory, warnings, and
                        every loop-closure decision (scan pair, transform, scores, accepted or why not);
                        with ground truth, the confirmed loops against it (against_ground_truth:
                        the worst errors, and how many are off by more than 0.5 m or 2 deg: false)
  map_view.png          perspective view of the map and trajectory, rendered offscreen by suma-view
                        (when it is beside suma; map_view.json: its camera; docs/viewer.md)
  trajectory.svg, trajectory_error.svg   with ground truth: top view of both, error over distance
  report.html           one self-contained page with the numbers and every picture: open it first
When the input has GNSS fixes (KITTI raw OXTS, a simulated drive's gnss.csv, rawlog GPS), also
  gnss_fixes.csv        the fixes with the antenna lever arm (what suma export reads)
  georef.json, map.las, map_enu.ply, trajectory.geojson, trajectory.kml, poses_utm_tum.txt, poses_enu_tum.txt,
  gnss_residuals.csv    the georeferenced outputs (suma export --help, docs/georeferencing.md)

SIGINT or SIGTERM (Ctrl-C) stops after the scan in progress and writes the outputs of the scans
processed; report.json then says "interrupted": true, the signal and scans_processed, and the exit
status is 130 (SIGINT) or 143 (SIGTERM). A second signal ends the process at once (no outputs).

Loop closure (paper step 4) is on by default: verified loops go to a pose graph (SuiteSparse
CHOLMOD) optimised in the background; the written poses and map are the optimised ones.

Memory is bounded by configuration: map.capacity surfels on the GPU (the active area around the
sensor), and map.host_memory_mib (256) of the old map in host memory; beyond that the oldest
scans' surfels go to an unlinked temporary file in TMPDIR (read back on revisits and for map.ply).

  --out DIR                    output directory (created; the outputs of an earlier run there are
                               removed first, other files kept; each file is written as NAME.tmp
                               and renamed when complete, report.json last)
  --sensor S                   sensor preset or YAML file (default: the one the data names, said on
                               stderr: a KITTI layout is the HDL-64E, a rawlog's Velodyne packets or
                               sensor label may name one; else kitti_hdl64). When the first scan does
                               not fit it (most points outside its vertical field of view, most image
                               rows empty, or no surfel after it) the run stops with an error
  --config FILE                YAML overlay with sections sensor, map, odometry, loops
                               (docs/configuration.md)
  --max-scans N                process at most N scans
  --skip-bad-scans             a scan that cannot be read is skipped with a warning and counted
                               (default: stop with an error naming the file and frame)
  --sensor-label L             MRPT rawlogs: which LiDAR
  --no-kitti-vertical-correction  KITTI input as the files hold it: by default every point's
                               elevation is raised by 0.205 deg, KITTI's HDL-64E intrinsic error
                               (decision 116; --kitti-vertical-correction, the default, is accepted);
                               the kitti_hdl64 image is raised with it (+3.205 .. -24.795 deg), so
                               add --config docs/sensor-kitti-as-recorded.yaml for the paper's rows
  --no-loops                   odometry only: no loop closure, no pose graph (for comparison)
  --view                       watch the run: starts suma-view live and feeds it over LCM (poses, the
                               map stream; docs/viewer.md); the poses are the same as without
  --view-lcm URL               the LCM URL for --view (default LCM's udpm; needs the multicast route)
  --geo-origin LAT,LON,ALT     origin of the ENU frame (default: the first usable GNSS fix)
  --lever-arm X,Y,Z            GNSS antenna in the sensor frame, m (default: the calibration's)
  --gnss-factors online|auto|on|off
                               GNSS factors bend the trajectory and map onto the fixes. online
                               (default when the input has fixes): position priors in the run's
                               own pose graph, from the moment the map-to-ENU frame can be estimated
                               (docs/georeferencing.md); auto / on: after the run instead (auto when
                               the rigid transform does not explain them; suma export --help); off
                               (= --no-gnss-factors): none, the poses of a run without fixes
  --gnss-odometry-sigma M      online GNSS factors: priors from the first frame estimate on, the
                               odometry trusted at this random-walk sigma per scan (default: no
                               priors until the fixes show drift, then 0.02 m; decisions 85, 110)
  --device D / --validation    Vulkan device and validation layer (see suma info --help)
)";

struct RunOptions {
  std::string input, out_dir;
  pipeline::PipelineConfig config;
  io::SourceOptions source;
  int max_scans = -1;  ///< -1: all
  bool skip_bad_scans = false;
  GeoExportOptions geo;
};

RunOptions parseOptions(const Args& args) {
  if (args.positionals().size() != 1) throw UsageError("expected one INPUT (see --help)");
  RunOptions o;
  o.input = args.positionals()[0];
  const auto out_dir = args.value("--out");
  if (!out_dir) throw UsageError("--out DIR is required");
  o.out_dir = *out_dir;
  o.source.sensor_label = args.value("--sensor-label", "");
  o.source.kitti_vertical_correction = !args.flag("--no-kitti-vertical-correction");
  o.max_scans = args.intValue("--max-scans", -1);
  o.skip_bad_scans = args.flag("--skip-bad-scans");
  o.geo = geoExportOptions(args, true);
  return o;
}

/// The pipeline's configuration once the input is open: the sensor (--sensor, else what the data
/// names, else kitti_hdl64), then the --config overlay and --no-loops.
void configure(const Args& args, const io::ScanSource& source, RunOptions& o) {
  o.config.sensor = chooseSensor(args, &source, "suma run");
  if (auto c = args.value("--config")) config::loadPipelineYaml(*c, o.config);
  if (args.flag("--no-loops")) o.config.loops.enabled = false;
}

/// The per-scan loop: every input scan through the pipeline (or skipped, on request), a line of
/// stats.csv each, and the capacity warnings once.
/// A stop signal (SIGINT, SIGTERM) ends the loop after the scan in progress: the outputs then cover
/// the scans processed.
/// With online GNSS factors (`gnss` not null) each fix goes to the pose graph once its scan's time is
/// reached, as a live receiver's would.
void runScans(pipeline::SumaPipeline& suma, const io::ScanSource& source, std::size_t n, const RunOptions& o,
              OutputDir& out, RunSummary& summary, ViewStream* view, pipeline::OptimiserLink* gnss) {
  const std::vector<GnssFix>& fixes = source.gnss();
  std::size_t next_fix = 0;
  StatsCsv stats(out);
  Progress progress(n);
  io::Prefetcher prefetch(source, 4, 0, n);
  CapacityWarnings capacity(o.config.map.capacity, o.config.loops.search_radius_m);
  SensorFitCheck fit(o.config.sensor, o.input);
  for (std::size_t i = 0; i < n && !stopRequested(); ++i) {
    pipeline::ScanResult r;
    std::optional<io::Prefetcher::Item> item;
    try {
      item = prefetch.next();
      if (!item) break;
    } catch (const InputError& e) {
      if (!o.skip_bad_scans) throw;
      warn(summary, std::string("skipped: ") + e.what());
    }
    const auto frame = static_cast<std::int64_t>(i);
    if (item) {
      fit.before(item->scan, frame);  // a sensor that does not fit stops the run, --skip-bad-scans or not
      try {
        r = suma.process(item->scan);
        if (view) view->publish(item->scan, r, suma);  // reads the result only: the poses cannot change
      } catch (const InputError& e) {
        if (!o.skip_bad_scans) throw;
        warn(summary, std::string("skipped: ") + e.what());
        item.reset();
      }
    }
    if (!item) {
      r = suma.skip(source.timestamp(i));
      ++summary.skipped;
    }
    fit.after(r, frame);
    for (; gnss && next_fix < fixes.size() && fixes[next_fix].timestamp_s <= r.timestamp_s; ++next_fix)
      gnss->addFix(fixes[next_fix]);
    stats.write(r);
    summarize(summary, r);
    capacity.check(summary, r);
    progress.update(i + 1, r.wall_ms > 0 ? 1000.0 / r.wall_ms : 0.0);
  }
  progress.finish();
  summary.stop_signal = stopSignal();
  stats.finish();
}

}  // namespace

std::string sigmaText(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f m", m);
  return buf;
}

std::string msText(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", ms);
  return buf;
}

/// georef.json's reason and the summary's line for online GNSS factors.
std::string describeOnlineGnss(const pipeline::OnlineGnssStats& s) {
  if (!s.first_scan) return "online GNSS factors: none (the frame could not be estimated: " + s.refusal + ")";
  const std::string frame = "frame from scan " + std::to_string(*s.first_scan) + ", " +
                            std::to_string(s.updates) + " updates, " + std::to_string(s.gated_out) +
                            " gated out";
  if (s.priors == 0)
    return "online GNSS factors: no priors in the pose graph (" + frame +
           "; the rigid transform explains the fixes: no drift found, decision 110)";
  return "online GNSS factors: " + std::to_string(s.priors) + " of " + std::to_string(s.fixes) +
         " fixes as position priors in the pose graph (" + frame + ", " + std::to_string(s.downweighted) +
         " down-weighted; odometry trusted at " + sigmaText(s.odometry_sigma_m) +
         (s.drift_scan ? ", drift found at scan " + std::to_string(*s.drift_scan) + ": " + s.drift_reason
                       : "") +
         ")";
}

int cmdRun(const std::vector<std::string>& argv) {
  Args args(argv,
            {"--out", "--sensor", "--config", "--max-scans", "--sensor-label", "--device", "--geo-origin",
             "--lever-arm", "--gnss-factors", "--gnss-odometry-sigma", "--view-lcm"},
            {"--skip-bad-scans", "--kitti-vertical-correction", "--no-kitti-vertical-correction",
             "--no-loops", "--validation", "--no-gnss-factors", "--view", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  RunOptions o = parseOptions(args);
  const auto source = io::openSource(o.input, o.source);
  configure(args, *source, o);
  const std::size_t n = o.max_scans < 0
                            ? source->size()
                            : std::min<std::size_t>(source->size(), static_cast<std::size_t>(o.max_scans));
  OutputDir out(o.out_dir);  // writable, and an earlier run's outputs removed, before any work
  installStopHandlers();

  gpu::Context ctx(gpuOptions(args));
  pipeline::SumaPipeline suma(ctx, o.config);
  std::unique_ptr<pipeline::OptimiserLink> graph;  // the pose graph, on its own thread
  // Online GNSS factors (decision 84): the graph also runs without loop closure, to bend the drive.
  const bool online_gnss = o.geo.gnss_factors == GeoExportOptions::Factors::Online && !source->gnss().empty();
  if (o.config.loops.enabled || online_gnss) {
    pipeline::OptimiserLinkOptions lo;
    if (online_gnss) {
      lo.gnss = true;
      lo.gnss_odometry_sigma_m = o.geo.odometry_sigma_m;
      lo.gnss_options.georef.origin = o.geo.origin;
      if (const auto& T = source->T_sensor_gnss()) lo.gnss_options.georef.T_sensor_gnss = *T;
      if (o.geo.lever_arm) lo.gnss_options.georef.T_sensor_gnss.translation() = *o.geo.lever_arm;
    }
    graph = std::make_unique<pipeline::OptimiserLink>(lo);
    suma.setPoseGraphLink(graph.get());
  }
  RunSummary summary;
  summary.input = source->describe();
  summary.device = ctx.info().name;
  summary.sensor = o.config.sensor;
  summary.driver = ctx.info().driver_name + " " + ctx.info().driver_info;
  summary.output_dir = o.out_dir;
  summary.scans_in_input = n;
  std::unique_ptr<ViewStream> view;  // --view: suma-view live, fed over LCM (decision 69)
  if (args.flag("--view") || args.value("--view-lcm"))
    view = std::make_unique<ViewStream>(args.value("--view-lcm", ""), o.out_dir);
  runScans(suma, *source, n, o, out, summary, view.get(), online_gnss ? graph.get() : nullptr);
  if (online_gnss) graph->updateGnss();  // the last fixes in
  // The last optimisation's result moves the map and the poses written.
  const Trajectory trajectory = suma.finish(graph.get());
  if (online_gnss) o.geo.online_summary = describeOnlineGnss(graph->gnssStats());
  summary.frames = trajectory.size();
  summary.loops_enabled = o.config.loops.enabled;
  summary.loops = suma.loopEvents();
  if (graph) summarizeOptimiser(summary, *graph);
  writeOutputs(
      out, trajectory, source->T_cam0_velo(), source->groundTruth(), suma, ctx, summary,
      [&](OutputDir& dir) { georeferenceRun(dir, source->gnss(), source->T_sensor_gnss(), o.geo, summary); });
  printSummary("suma run", summary);
  if (summary.stop_signal) return exitCodeForSignal(summary.stop_signal);
  return ctx.validationMessageCount() == 0 ? 0 : 1;
}

}  // namespace suma::cli
