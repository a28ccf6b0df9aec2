#include "run_outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <sys/resource.h>
#include <unistd.h>

#include "run_report.hpp"
#include "stop_signal.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/json.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/trajectory_io.hpp"
#include "suma/pipeline/map_export.hpp"

namespace suma::cli {

namespace {

/// The report's numbers: 6 significant digits, NaN and infinities as null.
std::string num(double v) { return jsonNumber(v, 6); }

std::size_t countLoops(const std::vector<loop::LoopEvent>& events, loop::LoopEvent::Kind kind) {
  return static_cast<std::size_t>(std::count_if(events.begin(), events.end(),
                                                [kind](const loop::LoopEvent& e) { return e.kind == kind; }));
}

void writeLoopEvent(std::ostringstream& j, const loop::LoopEvent& e) {
  const Eigen::Vector3d t = e.T_candidate_scan.translation();
  const Eigen::Quaterniond q(e.T_candidate_scan.linear());
  const auto& s = e.scores;
  j << "{\"scan\": " << e.scan << ", \"candidate\": " << e.candidate << ", \"stage\": " << jsonString(e.stage)
    << ", \"decision\": " << jsonString(loop::toString(e.kind)) << ", \"reason\": " << jsonString(e.reason)
    << ", \"edges\": " << e.edges << ",\n      \"T_candidate_scan\": {\"t\": [" << num(t.x()) << ", "
    << num(t.y()) << ", " << num(t.z()) << "], \"q_xyzw\": [" << num(q.x()) << ", " << num(q.y()) << ", "
    << num(q.z()) << ", " << num(q.w()) << "]}"
    << ",\n      \"scores\": {\"guess\": " << jsonString(loop::toString(s.guess))
    << ", \"icp_iterations\": " << s.iterations << ", \"inlier_ratio\": " << num(s.inlier_ratio)
    << ", \"rms_m\": " << num(s.rms_m) << ", \"correction_m\": " << num(s.correction_m)
    << ", \"correction_deg\": " << num(s.correction_deg) << ", \"drift_budget_m\": " << num(s.drift_budget_m)
    << ", \"residual_ratio\": " << num(s.residual_ratio) << ", \"valid_ratio\": " << num(s.valid_ratio)
    << ", \"outlier_ratio\": " << num(s.outlier_ratio) << "}"
    << ",\n      \"gpu\": {\"alignments\": " << e.cost.alignments
    << ", \"render_ms\": " << num(e.cost.render_ms) << ", \"align_ms\": " << num(e.cost.align_ms)
    << ", \"check_ms\": " << num(e.cost.check_ms) << ", \"reused_views\": " << e.cost.reused_views
    << ", \"render_slots\": " << e.cost.render_slots << "}}";
}

}  // namespace

StatsCsv::StatsCsv(OutputDir& out) : out_(out), path_(out.pending("stats.csv")) {
  f_ = std::fopen(path_.c_str(), "w");
  if (!f_) throw Error("cannot write '" + path_ + "' (" + std::strerror(errno) + ")");
  std::fprintf(
      f_,
      "scan,timestamp_s,status,icp_iterations,inliers,valid_pixels,rms_residual_m,surfels,"
      "surfels_created,surfels_dropped,surfels_host,surfels_offloaded,surfels_returned,loop_searched,"
      "loop_edges,wall_ms,rss_mib");
  for (const pipeline::Stage s : pipeline::kStages) std::fprintf(f_, ",gpu_%s_ms", pipeline::toString(s));
  std::fprintf(f_, ",surfels_render_model,surfels_map_update,surfels_compact\n");
}

StatsCsv::~StatsCsv() {
  if (f_) std::fclose(f_);
}

void StatsCsv::finish() {
  std::FILE* f = f_;
  f_ = nullptr;
  const bool failed = std::fflush(f) != 0 || std::ferror(f) != 0;
  const int err = errno;
  if (std::fclose(f) != 0 || failed)
    throw Error("write error on '" + path_ + "' (" + std::strerror(failed ? err : errno) + ")");
  out_.commit("stats.csv");
}

void StatsCsv::write(const pipeline::ScanResult& r) {
  std::fprintf(f_, "%u,%.9f,%s,%u,%.0f,%.0f,%.6f,%u,%u,%u,%llu,%u,%u,%d,%u,%.3f,%.1f", r.index, r.timestamp_s,
               pipeline::toString(r.status), r.icp_iterations, r.inliers, r.valid_pixels, r.rms_residual_m,
               r.surfels, r.surfels_created, r.surfels_dropped,
               static_cast<unsigned long long>(r.surfels_host), r.surfels_offloaded, r.surfels_returned,
               r.loop_searched ? 1 : 0, r.loop_edges, r.wall_ms, currentRssMib());
  for (const pipeline::Stage s : pipeline::kStages) std::fprintf(f_, ",%.3f", r.gpu_ms.ms(s));
  std::fprintf(f_, ",%u,%u,%u\n", r.surfels_render_model, r.surfels_map_update, r.surfels_compact);
  // A row per scan on disk: a watcher can follow stats.csv.tmp, and a full disk shows at once.
  if (std::fflush(f_) != 0 || std::ferror(f_))
    throw Error("write error on '" + path_ + "' (" + std::strerror(errno) + ")");
}

void writeReportJson(const std::string& path, const RunSummary& s) {
  std::ostringstream j;
  j << std::setprecision(6) << "{\n"
    << "  \"input\": " << jsonString(s.input) << ",\n"
    << "  \"status\": " << (s.stop_signal ? "\"interrupted\"" : "\"complete\"") << ",\n"
    << "  \"interrupted\": " << (s.stop_signal ? "true" : "false") << ",\n"
    << "  \"signal\": " << (s.stop_signal ? jsonString(signalName(s.stop_signal)) : "null") << ",\n"
    << "  \"scans_in_input\": " << s.scans_in_input << ",\n"
    << "  \"scans_processed\": " << s.wall_ms.size() << ",\n"
    << "  \"device\": " << jsonString(s.device) << ",\n"
    << "  \"driver\": " << jsonString(s.driver) << ",\n"
    << "  \"sensor\": {\"name\": " << jsonString(s.sensor.name) << ", \"width\": " << s.sensor.width
    << ", \"height\": " << s.sensor.height << ", \"fov_up_deg\": " << num(s.sensor.fov_up_deg)
    << ", \"fov_down_deg\": " << num(s.sensor.fov_down_deg)
    << ", \"min_range_m\": " << num(s.sensor.min_range_m)
    << ", \"max_range_m\": " << num(s.sensor.max_range_m) << "},\n"
    << "  \"frames\": " << s.frames << ",\n"
    << "  \"skipped_frames\": " << s.skipped << ",\n"
    << "  \"lost_frames\": " << s.lost << ",\n"
    << "  \"frame_to_frame_frames\": " << s.recovered << ",\n"
    << "  \"degenerate_frames\": " << s.degenerate << ",\n"
    << "  \"median_scan_ms\": " << num(eval::quantile(s.wall_ms, 0.5)) << ",\n"
    << "  \"p95_scan_ms\": " << num(eval::quantile(s.wall_ms, 0.95)) << ",\n"
    << "  \"hz\": " << num(eval::quantile(s.wall_ms, 0.5) > 0 ? 1000.0 / eval::quantile(s.wall_ms, 0.5) : 0.0)
    << ",\n"
    << "  \"peak_rss_mib\": " << num(s.peak_rss_mib) << ",\n"
    << "  \"peak_rss_before_export_mib\": " << num(s.peak_rss_before_export_mib) << ",\n"
    << "  \"spill_file_mib\": " << num(s.spill_file_mib) << ",\n"
    << "  \"map_surfels\": " << s.map_surfels << ",\n"
    << "  \"host_surfels_peak\": " << s.host_surfels_peak << ",\n"
    << "  \"return_deferred_scans\": " << s.return_deferred_scans << ",\n"
    << "  \"return_deferred_nearest_m\": "
    << (s.return_deferred_scans > 0 ? num(s.return_deferred_nearest_m) : std::string("null")) << ",\n"
    << "  \"median_gpu_ms\": {";
  for (std::size_t i = 0; i < s.gpu_ms.size(); ++i) {
    j << (i ? ", " : "") << jsonString(s.gpu_ms[i].first) << ": "
      << num(eval::quantile(s.gpu_ms[i].second, 0.5));
  }
  j << "},\n  \"loop_closure\": {\"enabled\": " << (s.loops_enabled ? "true" : "false")
    << ", \"confirmed\": " << countLoops(s.loops, loop::LoopEvent::Kind::Confirmed)
    << ", \"rejected\": " << countLoops(s.loops, loop::LoopEvent::Kind::Rejected)
    << ", \"loop_edges\": " << s.loop_edges << ", \"optimisations\": " << s.optimisations
    << ", \"optimiser_ms\": " << num(s.optimiser_ms)
    << ", \"optimiser_last\": " << jsonString(s.optimiser_message) << ",\n    \"against_ground_truth\": ";
  if (const auto& t = s.loop_truth) {
    j << "{\"reference\": " << jsonString(s.loop_truth_reference) << ", \"checked\": " << t->checked
      << ", \"off\": " << t->off << ", \"off_means\": \"more than 0.5 m or 2 deg from the reference\""
      << ", \"worst_m\": " << num(t->worst_m) << ", \"worst_deg\": " << num(t->worst_deg) << "}";
  } else {
    j << "null";
  }
  j << ",\n    \"events\": [";
  for (std::size_t i = 0; i < s.loops.size(); ++i) {
    j << (i ? ",\n      " : "\n      ");
    writeLoopEvent(j, s.loops[i]);
  }
  j << "]},\n  \"georeference\": " << jsonString(s.georeference) << ",\n  \"warnings\": [";
  for (std::size_t i = 0; i < s.warnings.size(); ++i) j << (i ? ", " : "") << jsonString(s.warnings[i]);
  j << "],\n  \"outputs\": [";
  for (std::size_t i = 0; i < s.outputs.size(); ++i) j << (i ? ", " : "") << jsonString(s.outputs[i]);
  j << "]";
  if (!s.deployment.empty()) {  // suma odometry: the LCM side's counters
    j << ",\n  \"deployment\": {";
    for (std::size_t i = 0; i < s.deployment.size(); ++i) {
      j << (i ? ", " : "") << jsonString(s.deployment[i].first) << ": " << s.deployment[i].second;
    }
    j << "}";
  }
  j << "\n}\n";
  std::ofstream out(path);
  out << j.str();
  out.close();
  if (!out) throw Error("cannot write '" + path + "' (" + std::strerror(errno) + ")");
}

void addTiming(RunSummary& s, const pipeline::ScanResult& r) {
  eval::TimingPlotInput& t = s.timing;
  if (t.ms.empty()) {
    t.ms.push_back({"wall", {}});
    for (const pipeline::Stage st : pipeline::kStages) t.ms.push_back({pipeline::toString(st), {}});
    t.counts = {{"slots in use", {}}, {"drawn by render_model", {}}};
  }
  t.ms[0].values.push_back(r.wall_ms);
  for (std::size_t k = 0; k < pipeline::kStageCount; ++k)
    t.ms[k + 1].values.push_back(r.gpu_ms.ms(pipeline::kStages[k]));
  t.counts[0].values.push_back(r.surfels);
  t.counts[1].values.push_back(r.surfels_render_model);
}

void writeTimingSvg(const std::string& path, const RunSummary& s) {
  if (s.timing.ms.empty() || s.timing.ms[0].values.empty()) return;
  eval::TimingPlotInput in = s.timing;
  std::ostringstream title;
  title << std::setprecision(4) << "suma run on " << s.device << ": " << s.wall_ms.size() << " scans, median "
        << eval::quantile(s.wall_ms, 0.5) << " ms, p95 " << eval::quantile(s.wall_ms, 0.95)
        << " ms per scan (wall; the stages are GPU time)";
  in.title = title.str();
  in.stacked = true;  // the stages run one after the other: stacked, they show where the time goes
  eval::writeTimingPlot(path, in);
}

Progress::Progress(std::size_t total) : total_(total), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::update(std::size_t done, double hz) {
  if (!tty_) return;
  const int width = 30;
  const int filled = total_ ? static_cast<int>(width * done / total_) : width;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.1f Hz ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total_, hz);
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

double currentRssMib() {
  // /proc/self/statm: size resident shared ... in pages (Linux); 0 where unavailable.
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0.0;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (n != 2) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peakRssMib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void summarize(RunSummary& s, const pipeline::ScanResult& r) {
  s.wall_ms.push_back(r.wall_ms);
  addTiming(s, r);
  auto add = [&](const std::string& name, double ms) {
    auto it = std::find_if(s.gpu_ms.begin(), s.gpu_ms.end(), [&](const auto& e) { return e.first == name; });
    if (it == s.gpu_ms.end()) {
      s.gpu_ms.push_back({name, {}});
      it = s.gpu_ms.end() - 1;
    }
    it->second.push_back(ms);
  };
  for (const pipeline::Stage stage : pipeline::kStages) {
    if (r.gpu_ms.ran(stage)) add(pipeline::toString(stage), r.gpu_ms.ms(stage));
  }
  if (r.gpu_ms.ran(pipeline::Stage::MapUpdate)) {
    for (std::size_t k = 0; k < mapping::kUpdatePassCount; ++k) {
      add(std::string("map_update.") + mapping::toString(static_cast<mapping::UpdatePass>(k)),
          r.map_pass_ms[k]);
    }
  }
  s.lost += r.status == pipeline::TrackingStatus::Lost;
  s.recovered += r.status == pipeline::TrackingStatus::RecoveredFrameToFrame;
  s.degenerate += r.status == pipeline::TrackingStatus::Degenerate;
  s.host_surfels_peak = std::max<std::uint64_t>(s.host_surfels_peak, r.surfels_host);
}

void warn(RunSummary& summary, const std::string& w) {
  summary.warnings.push_back(w);
  std::cerr << "\nwarning: " << w << "\n";
}

CapacityWarnings::CapacityWarnings(std::uint32_t capacity, double loop_search_radius_m)
    : capacity_("surfel capacity (" + std::to_string(capacity) + ")"),
      loop_search_radius_m_(loop_search_radius_m) {}

void CapacityWarnings::check(RunSummary& summary, const pipeline::ScanResult& r) {
  const std::string& capacity = capacity_;
  if ((r.surfels_dropped > 0 || r.evict_before > 0) && !warned_capacity_) {
    warned_capacity_ = true;
    warn(summary, capacity + " reached at scan " + std::to_string(r.index) +
                      ": the oldest surfels are evicted (raise map.capacity to keep them)");
  }
  if (r.return_deferred == 0) return;
  summary.return_deferred_nearest_m =
      summary.return_deferred_scans == 0
          ? r.return_deferred_nearest_m
          : std::min(summary.return_deferred_nearest_m, r.return_deferred_nearest_m);
  ++summary.return_deferred_scans;
  // The nearest poses return first: what waits lies at the edge of the active area, outside the
  // loop search, unless the map is full of what is near (decision 114).
  if (r.return_deferred_nearest_m < loop_search_radius_m_ && !warned_return_) {
    warned_return_ = true;
    std::ostringstream d;
    d << std::fixed << std::setprecision(1) << r.return_deferred_nearest_m;
    warn(summary, capacity + " full at scan " + std::to_string(r.index) + ": " +
                      std::to_string(r.return_deferred) + " surfels of the old map from " + d.str() +
                      " m away stay in host memory, within the loop search radius (raise map.capacity "
                      "where the device allows, or lower map.offload_hysteresis_m)");
  }
}

void summarizeOptimiser(RunSummary& summary, const pipeline::OptimiserLink& graph) {
  const auto st = graph.optimiser().stats();
  summary.loop_edges = graph.loopEdges();
  summary.optimisations = st.optimisations;
  summary.optimiser_ms = st.total_ms;
  if (const auto last = graph.optimiser().lastResult())
    summary.optimiser_message = graph::toString(last->stop);
}

void checkLoopsAgainstTruth(RunSummary& summary, const std::vector<GroundTruth>& references) {
  if (!summary.loops_enabled || references.empty()) return;
  const GroundTruth* ref = &references.front();
  for (const char* preferred : {"oxts_ins", "kitti_poses"}) {
    for (const GroundTruth& g : references) {
      if (g.name == preferred) ref = &g;
    }
  }
  std::vector<eval::RelativePose> measured;
  for (const loop::LoopEvent& e : summary.loops) {
    if (e.kind == loop::LoopEvent::Kind::Confirmed)
      measured.push_back({e.candidate, e.scan, e.T_candidate_scan});
  }
  summary.loop_truth = eval::checkRelativePoses(measured, ref->poses);
  summary.loop_truth_reference = ref->name;
}

void writeOutputs(OutputDir& out, const Trajectory& trajectory,
                  const std::optional<Eigen::Isometry3d>& T_cam0_velo,
                  const std::vector<GroundTruth>& references, const pipeline::SumaPipeline& suma,
                  const gpu::Context& ctx, RunSummary& summary,
                  const std::function<void(OutputDir&)>& after_map) {
  // KITTI pose files have one pose per scan at the scan's time; a deskewed pose is at its sweep's
  // middle (decision 113), so they get the poses at the scans' times (the same poses without deskew).
  const Trajectory at_scans = posesAtTimes(trajectory, suma.scanTimes());
  out.write("poses_kitti.txt", [&](const std::string& p) { io::writeKittiPoses(p, at_scans); });
  if (const auto& Tr = T_cam0_velo) {
    io::KittiWriteOptions o;
    o.T_cam0_velo = *Tr;
    out.write("poses_kitti_cam0.txt", [&](const std::string& p) { io::writeKittiPoses(p, at_scans, o); });
  }
  out.write("poses_tum.txt", [&](const std::string& p) { io::writeTumTrajectory(p, trajectory); });
  for (GroundTruth gt : references) {  // the references, for `suma eval`
    gt.poses.resize(std::min(gt.poses.size(), at_scans.size()));
    out.write("ground_truth_" + gt.name + ".txt",
              [&](const std::string& p) { io::writeKittiPoses(p, gt.poses); });
  }
  checkLoopsAgainstTruth(summary, references);
  summary.peak_rss_before_export_mib = peakRssMib();
  summary.spill_file_mib = static_cast<double>(suma.map().hostStore().spillFileBytes()) / (1024.0 * 1024.0);
  out.write("map.ply",
            [&](const std::string& p) { summary.map_surfels = pipeline::writeSurfelPly(p, suma.map()); });
  out.write("map_top.png",
            [&](const std::string& p) { pipeline::writeTopViewPng(p, suma.map(), trajectory); });
  if (after_map) after_map(out);
  summary.peak_rss_mib = peakRssMib();
  if (ctx.validationMessageCount() > 0) {
    summary.warnings.push_back(std::to_string(ctx.validationMessageCount()) + " Vulkan validation messages");
  }
  if (!summary.timing.ms.empty() && !summary.timing.ms[0].values.empty())
    out.write("timing.svg", [&](const std::string& p) { writeTimingSvg(p, summary); });
  writeGroundTruthPlots(out.path(), at_scans, references);
  std::vector<std::string> notes;  // suma-view's perspective picture (a child process: decision 69)
  if (const std::string why = renderPerspective(out.path()); !why.empty()) {
    notes.push_back(why);
    std::cerr << "note: " << why << "\n";
  }
  writeReport(out, summary);
  // The page a user opens first: built from report.json (written just before), so it comes last.
  writeReportHtml(out.path(), summary, notes);
}

void writeReport(OutputDir& out, RunSummary& summary) {
  summary.outputs = out.files();
  summary.outputs.push_back("report.json");
  out.write("report.json", [&](const std::string& p) { writeReportJson(p, summary); });
}

void printSummary(const std::string& command, const RunSummary& summary) {
  std::cout << command << ": " << summary.frames << " scans (" << summary.skipped << " skipped, "
            << summary.lost << " lost, " << summary.recovered << " frame-to-frame) on " << summary.device
            << "\n"
            << "  median " << eval::quantile(summary.wall_ms, 0.5) << " ms/scan, p95 "
            << eval::quantile(summary.wall_ms, 0.95) << " ms, peak RSS " << summary.peak_rss_mib << " MiB, "
            << summary.map_surfels << " surfels\n";
  if (summary.loops_enabled) {
    std::cout << "  loop closure: " << countLoops(summary.loops, loop::LoopEvent::Kind::Confirmed)
              << " loops confirmed";
    if (const auto& t = summary.loop_truth; t && t->checked > 0) {
      char worst[64];
      std::snprintf(worst, sizeof worst, "%.3f m, %.2f deg", t->worst_m, t->worst_deg);
      std::cout << "; against ground_truth_" << summary.loop_truth_reference << ".txt: worst " << worst
                << "; "
                << (t->off == 0 ? std::string("none false")
                                : std::to_string(t->off) + " FALSE (more than 0.5 m or 2 deg off)");
    }
    std::cout << "\n";
  }
  if (!summary.georeference.empty()) std::cout << "  " << summary.georeference << "\n";
  if (summary.stop_signal) {
    std::cout << "  interrupted by " << signalName(summary.stop_signal) << " after " << summary.wall_ms.size()
              << " of " << summary.scans_in_input << " scans: the outputs cover the scans processed\n";
  }
  std::cout << "  outputs in " << summary.output_dir << "\n";
}

void georeferenceRun(OutputDir& out, const std::vector<GnssFix>& fixes,
                     const std::optional<Eigen::Isometry3d>& T_sensor_gnss, const GeoExportOptions& options,
                     RunSummary& summary) {
  namespace fs = std::filesystem;
  if (fixes.empty()) {
    summary.georeference = "not georeferenced: the input has no GNSS fixes";
    return;
  }
  out.write("gnss_fixes.csv", [&](const std::string& p) { io::writeGnssCsv(p, fixes, T_sensor_gnss); });
  // Written into a staging directory by the export, then moved in: no half-written file in DIR.
  const fs::path staging = out.path() / "georef.tmp";
  fs::create_directories(staging);
  try {
    const GeoExportResult r = exportGeoreferenced(out.path().string(), staging.string(), options);
    summary.georeference = describe(r);
    out.commitDirectory(staging, r.files);
  } catch (const geo::GeorefError& e) {
    fs::remove_all(staging);
    summary.georeference = std::string("not georeferenced: ") + e.what();
    warn(summary, summary.georeference);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
}

}  // namespace suma::cli
