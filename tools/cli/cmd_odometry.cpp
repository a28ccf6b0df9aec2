// suma odometry: the SuMa pipeline as a process of the live deployment: scans from LCM
// (deploy::OdometryNode), the pose graph in `suma graph` (deploy::LcmGraphLink) or in process, and
// the outputs of `suma run`.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "gpu_options.hpp"
#include "lcm_process.hpp"
#include "output_dir.hpp"
#include "run_outputs.hpp"
#include "sensor_choice.hpp"
#include "suma/config/pipeline_yaml.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/lcm_graph_link.hpp"
#include "suma/deploy/odometry_node.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"

namespace suma::cli {

namespace {

namespace fs = std::filesystem;

const char* kHelp = R"(usage: suma odometry --out DIR [options]

The odometry of a live deployment (docs/deployment.md): the pipeline of `suma run` over the scans
of SUMA_SCAN (scan_t from `suma driver`). Publishes every scan's pose (pose_t on SUMA_ODOMETRY_POSE,
scan_id = the driver's seq), acknowledges the stream (scan_ack_t on SUMA_SCAN_ACK) and a status
(SUMA_STATUS) every second. When the driver announces the end (SUMA_SCAN_END), or on SIGINT /
SIGTERM, it finishes and writes to DIR what `suma run` writes (poses_kitti.txt, poses_tum.txt,
map.ply, map_top.png, stats.csv, timing.svg, report.json with the deployment's counters); no
calibration or ground truth travels over LCM, so no poses_kitti_cam0.txt or ground_truth_*.txt.
The GNSS fixes of SUMA_GNSS (gnss_t, with the antenna calibration the driver's source has)
georeference the run as suma run's input fixes do: georef.json, map.las, map_enu.ply,
trajectory.geojson / .kml, poses in UTM and ENU (docs/georeferencing.md). --lossless ends only
with every fix the driver announced (it resends lost ones); live, a lost fix stays lost.
After a signal report.json says "interrupted": true and which signal; the exit status stays 0 (a
signal is how a live process is stopped); a second signal ends it at once, without outputs.

Live (default): when it falls behind, it processes the newest scan and drops the older ones
(counted: status, report.json). --lossless: every scan in order (with `suma driver --lossless`).

  --out DIR          output directory (created; an earlier run's outputs there are removed first,
                     each file written as NAME.tmp and renamed when complete, as suma run)
  --lcm URL          LCM provider (default: LCM's, or $LCM_DEFAULT_URL); 2 MB scans over udpm need
                     recv_buf_size=4194304 in the URL and net.core.rmem_max at least that
  --lossless         process every scan in seq order, acknowledge each (the driver's --lossless)
  --graph G          where the pose graph runs with loops on: lcm (default: `suma graph` over LCM,
                     SUMA_GRAPH_EDGE / SUMA_GRAPH_ACK / SUMA_GRAPH_POSES) or local (in this process)
  --graph-timeout S  at the end, wait at most S seconds for the graph's acknowledgements and last
                     corrections (default 30)
  --sensor S / --config FILE / --no-loops / --device D / --validation: as suma run
  --geo-origin LAT,LON,ALT / --lever-arm X,Y,Z: the georeferencing's options, as suma run
  --gnss-factors online|auto|on|off / --no-gnss-factors
                     online (default with loops on): the fixes go to the pose graph with the edges
                     (`suma graph`, or the local graph with --graph local) and become position priors
                     there as in suma run's online mode (from the first fix; the end sends the last
                     ones and waits, bounded by --graph-timeout, for that optimisation); the post-run
                     step then only places the bent trajectory. auto / on / off (= --no-gnss-factors):
                     no fixes to the graph, the post-run GNSS factors of suma run's auto / on / off.
                     With --no-loops there is no graph: online is auto
  --gnss-odometry-sigma M  with --graph local: as suma run (for `suma graph`, give it to suma graph)
  --status-period S  seconds between two status_t (default 1)
  --quiet            no start and stop lines on stderr
)";

}  // namespace

int cmdOdometry(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"--out", "--lcm", "--graph", "--graph-timeout", "--sensor", "--config", "--device", "--geo-origin",
       "--lever-arm", "--gnss-factors", "--gnss-odometry-sigma", "--status-period"},
      {"--lossless", "--no-loops", "--validation", "--quiet", "--no-gnss-factors", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const auto out_dir = args.value("--out");
  if (!out_dir) throw UsageError("--out DIR is required (see suma odometry --help)");
  pipeline::PipelineConfig config;
  config.sensor = chooseSensor(args, nullptr, "suma odometry");  // no data to ask: --sensor or kitti_hdl64
  if (auto c = args.value("--config")) config::loadPipelineYaml(*c, config);
  if (args.flag("--no-loops")) config.loops.enabled = false;
  const std::string graph_where = args.value("--graph", "lcm");
  if (graph_where != "lcm" && graph_where != "local") throw UsageError("--graph must be lcm or local");
  const double graph_timeout_s = args.doubleValue("--graph-timeout", 30.0);
  const double status_period_s = args.doubleValue("--status-period", 1.0);
  if (!(status_period_s > 0.0)) throw UsageError("--status-period must be positive");
  const bool quiet = args.flag("--quiet");
  GeoExportOptions geo_options = geoExportOptions(args, true);
  deploy::useFixedMallocThresholds();  // a long-running process: freed big blocks go back (decision 100)
  OutputDir out(*out_dir);             // writable, and an earlier run's outputs removed, before any work

  const auto lcm = openLcm(args.value("--lcm", ""), "suma odometry", !quiet);
  installStopHandlers();
  deploy::OdometryNodeOptions no;
  no.lossless = args.flag("--lossless");
  no.status_period_s = status_period_s;
  no.on_warning = [](const std::string& w) { std::cerr << "suma odometry: warning: " << w << "\n"; };
  // The map stream for viewers: the surfels the map gained since the last message (decision 106).
  pipeline::SumaPipeline* pipe = nullptr;
  no.map_source = [&]() -> std::vector<Eigen::Vector3f> {
    return pipe == nullptr ? std::vector<Eigen::Vector3f>{} : pipe->takeNewSurfelCentres();
  };
  deploy::OdometryNode node(*lcm, no);

  gpu::Context ctx(gpuOptions(args));
  pipeline::SumaPipeline suma(ctx, config);
  pipe = &suma;
  std::unique_ptr<pipeline::OptimiserLink> local;
  std::unique_ptr<deploy::LcmGraphLink> remote;
  // Online GNSS factors (decision 104): the fixes go to the graph, which switches them on at the first.
  const bool online_gnss =
      geo_options.gnss_factors == GeoExportOptions::Factors::Online && config.loops.enabled;
  if (geo_options.gnss_factors == GeoExportOptions::Factors::Online && !online_gnss)
    geo_options.gnss_factors = GeoExportOptions::Factors::Auto;  // no graph to bend in: as before
  if (config.loops.enabled && graph_where == "local") {
    pipeline::OptimiserLinkOptions lo;
    lo.gnss_from_first_fix = online_gnss;
    lo.gnss_options.georef.origin = geo_options.origin;
    lo.gnss_odometry_sigma_m = geo_options.odometry_sigma_m;
    local = std::make_unique<pipeline::OptimiserLink>(lo);
    suma.setPoseGraphLink(local.get());
  } else if (config.loops.enabled) {
    deploy::LcmGraphLinkOptions lo;
    lo.publish_poses = false;  // the node publishes pose_t with the driver's seq
    remote = std::make_unique<deploy::LcmGraphLink>(*lcm, lo);
    suma.setPoseGraphLink(remote.get());
  }
  // The status's extra counters are read on this thread (node.poll() and node.status() run in the
  // loop below, between scans), so the map's host store can be asked without a lock.
  node.setExtraStatus(
      [&] {
        const auto& host = suma.map().hostStore();
        std::vector<std::pair<std::string, std::int64_t>> c = {
            {"spill_file_bytes", static_cast<std::int64_t>(host.spillFileBytes())},
            {"spilled_bytes", static_cast<std::int64_t>(host.spilledBytes())},
            {"spilled_peak_bytes", static_cast<std::int64_t>(host.spilledPeakBytes())},
            {"spill_free_bytes", static_cast<std::int64_t>(host.spillFileFreeBytes())}};
        if (remote) {
          const auto s = remote->stats();
          c.insert(c.end(), {{"edges_sent", static_cast<std::int64_t>(s.edges_sent)},
                             {"edges_resent", static_cast<std::int64_t>(s.edges_resent)},
                             {"edges_acked_seq", s.acked_seq},
                             {"edges_unacknowledged", static_cast<std::int64_t>(remote->unacknowledged())},
                             {"corrections_applied", static_cast<std::int64_t>(s.corrections_applied)},
                             {"corrections_stale", static_cast<std::int64_t>(s.corrections_stale)},
                             {"graph_decode_errors", static_cast<std::int64_t>(s.decode_errors)}});
        }
        return c;
      },
      [&]() -> std::int64_t { return remote ? remote->stats().revision : 0; });
  std::atomic<bool> done{false};
  std::thread handler([&] {
    while (!done) lcm->handleTimeout(50);
  });
  struct JoinHandler {
    std::atomic<bool>& done;
    std::thread& t;
    ~JoinHandler() {
      done = true;
      if (t.joinable()) t.join();
    }
  } join_handler{done, handler};

  if (!quiet) {
    std::cerr << "suma odometry: " << (no.lossless ? "lossless" : "live") << ", loops "
              << (config.loops.enabled ? "on (graph " + graph_where + ")" : std::string("off")) << ", on "
              << ctx.info().name << "; waiting for scans on SUMA_SCAN\n";
  }
  // The calibration the fixes carried, the lever arm overridden by --lever-arm as suma run does.
  const auto calibration = [&]() -> std::optional<Eigen::Isometry3d> {
    std::optional<Eigen::Isometry3d> T = node.gnssCalibration();
    if (geo_options.lever_arm) {
      if (!T) T = Eigen::Isometry3d::Identity();
      T->translation() = *geo_options.lever_arm;
    }
    return T;
  };
  std::size_t fixes_forwarded = 0;
  bool local_calibrated = false;
  const auto forward = [&](const std::vector<GnssFix>& fixes) {
    if (fixes.empty()) return;
    fixes_forwarded += fixes.size();
    if (remote) remote->addFixes(fixes, calibration());
    if (local) {
      if (!local_calibrated) {
        if (const auto T = calibration()) local->setGnssCalibration(*T);
        local_calibrated = true;
      }
      for (const GnssFix& f : fixes) local->addFix(f);
    }
  };
  RunSummary summary;
  summary.input = "LCM " + args.value("--lcm", std::string("(default URL)")) + " SUMA_SCAN";
  summary.device = ctx.info().name;
  summary.sensor = config.sensor;
  summary.driver = ctx.info().driver_name + " " + ctx.info().driver_info;
  summary.output_dir = *out_dir;
  {
    StatsCsv stats(out);
    CapacityWarnings capacity(config.map.capacity, config.loops.search_radius_m);
    SensorFitCheck fit(config.sensor, "LCM SUMA_SCAN seq");
    while (!stopRequested()) {
      const auto in = node.next(0.05);
      node.poll();
      if (remote) remote->poll();
      if (!in) {
        if (node.ended()) break;
        continue;
      }
      pipeline::ScanResult r;
      fit.before(in->scan, in->seq);  // a sensor that does not fit the scans stops the process
      try {
        r = suma.process(in->scan);
      } catch (const InputError& e) {  // a live process keeps going: the scan is skipped, counted
        node.warn("pipeline", std::string("skipped: ") + e.what());
        warn(summary, std::string("skipped: ") + e.what());
        r = suma.skip(in->scan.timestamp_s);
        ++summary.skipped;
      }
      fit.after(r, in->seq);
      node.done(*in, r.T_world_sensor_at_scan,
                deploy::poseStatusCode(r.status));  // stamped with the scan's time
      // As suma run hands fixes to its graph: those whose time this scan reached, after the scan;
      // over LCM they ride on the next edge.
      if (online_gnss) forward(node.takeFixesUpTo(r.timestamp_s));
      stats.write(r);
      summarize(summary, r);
      capacity.check(summary, r);
    }
    stats.finish();
  }
  summary.stop_signal = stopSignal();  // a stop signal is this process's ordinary end: exit status 0
  summary.scans_in_input = node.stats().scans_received;
  // The end: the last fixes to the graph (a FIXES entry over LCM: the graph updates its GNSS factors
  // and answers), as suma run's last updateGnss().
  if (online_gnss) forward(node.takeAllFixes());
  std::int64_t answer_seq = remote ? remote->lastLoopSeq() : -1;
  if (remote && fixes_forwarded > 0) answer_seq = remote->sendFixes();
  if (local && fixes_forwarded > 0) local->updateGnss();
  // The graph process has every edge and has answered the last loop (and the FIXES entry).
  if (remote) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(graph_timeout_s);
    while (std::chrono::steady_clock::now() < until &&
           (remote->unacknowledged() > 0 || remote->correctionsEdgeSeq() < answer_seq)) {
      remote->poll();
      node.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (remote->unacknowledged() > 0 || remote->correctionsEdgeSeq() < answer_seq) {
      warn(summary, std::to_string(remote->unacknowledged()) + " edges unacknowledged / last " +
                        (fixes_forwarded > 0 ? "FIXES entry" : "loop") +
                        " unanswered by the graph process after " + std::to_string(graph_timeout_s) +
                        " s (is suma graph running?)");
    }
  }
  const Trajectory trajectory = suma.finish(local.get());
  summary.frames = trajectory.size();
  summary.loops_enabled = config.loops.enabled;
  summary.loops = suma.loopEvents();
  if (local) summarizeOptimiser(summary, *local);
  if (online_gnss) {
    geo_options.online_summary =
        local ? describeOnlineGnss(local->gnssStats())
              : "online GNSS factors in the graph process: " + std::to_string(fixes_forwarded) +
                    " fixes forwarded; suma graph's status counts priors, updates, gated fixes";
  }
  if (remote) {
    summary.loop_edges = remote->stats().loop_edges_sent;
    summary.optimisations = remote->stats().corrections_applied;  // the graph process's, as applied here
  }
  const status_t st = node.status();
  for (int i = 0; i < st.num_counters; ++i)
    summary.deployment.emplace_back(st.counter_names[i], st.counter_values[i]);
  if (trajectory.empty()) {  // stopped before any scan came: the report says so, nothing else to write
    warn(summary, "no scan received: no poses, no map");
    writeReport(out, summary);
  } else {
    // The fixes received on SUMA_GNSS georeference the run as suma run's input fixes do.
    writeOutputs(out, trajectory, std::nullopt, {}, suma, ctx, summary, [&](OutputDir& dir) {
      georeferenceRun(dir, node.gnssFixes(), node.gnssCalibration(), geo_options, summary);
    });
  }
  node.poll();
  if (!quiet) {
    const auto s = node.stats();
    std::cerr << "suma odometry: " << s.scans_processed << " scans processed of " << s.scans_received
              << " received (" << s.scans_dropped << " dropped as superseded, " << s.scans_lost << " lost, "
              << s.scans_duplicate << " duplicates, " << s.decode_errors + s.invalid_messages
              << " bad messages)" << (s.end_seen ? "" : ", stopped before the end of the stream") << "\n";
  }
  printSummary("suma odometry", summary);
  return ctx.validationMessageCount() == 0 ? 0 : 1;
}

}  // namespace suma::cli
