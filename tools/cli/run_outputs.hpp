#pragma once
// The files `suma run` writes, and its progress line.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "georef_export.hpp"
#include "output_dir.hpp"
#include "suma/core/gnss.hpp"
#include "suma/core/sensor.hpp"
#include "suma/core/trajectory.hpp"
#include "suma/eval/loop_truth.hpp"
#include "suma/eval/timing_plot.hpp"
#include "suma/gpu/context.hpp"
#include "suma/loop/loop_closer.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"

namespace suma::cli {

/// stats.csv: one row per processed scan, written as stats.csv.tmp over the run (a watcher can follow
/// it) and renamed to stats.csv by finish().
class StatsCsv {
 public:
  explicit StatsCsv(OutputDir& out);
  ~StatsCsv();
  StatsCsv(const StatsCsv&) = delete;
  StatsCsv& operator=(const StatsCsv&) = delete;
  void write(const pipeline::ScanResult& r);
  /// Flushes, closes and commits stats.csv; throws suma::Error naming it when a write failed.
  void finish();

 private:
  OutputDir& out_;
  std::FILE* f_;
  std::string path_;
};

struct RunSummary {
  std::string input, device, driver, output_dir;
  SensorGeometry sensor;  ///< the image the run projected into (report.json "sensor")
  std::size_t frames = 0, skipped = 0;
  std::vector<double> wall_ms;
  std::vector<std::pair<std::string, std::vector<double>>> gpu_ms;  ///< per stage over scans
  eval::TimingPlotInput timing;  ///< every scan's wall and stage times and surfels, for timing.svg
  double peak_rss_mib = 0.0;
  double peak_rss_before_export_mib = 0.0;  ///< the run itself, without writing map.ply / map_top.png
  double spill_file_mib = 0.0;              ///< the host store's spill file at the end (decision 37)
  std::size_t map_surfels = 0;
  std::uint64_t host_surfels_peak = 0;  ///< most surfels held in host memory (outside the active area)
  /// Scans whose compaction left part of the old map near the sensor on the host (the map full),
  /// and the nearest of those surfels' poses to the sensor over the run (decision 114).
  std::size_t return_deferred_scans = 0;
  double return_deferred_nearest_m = 0.0;
  std::vector<std::string> warnings;
  std::size_t lost = 0, recovered = 0, degenerate = 0;
  bool loops_enabled = false;
  std::vector<loop::LoopEvent> loops;
  std::size_t loop_edges = 0;
  std::size_t optimisations = 0;
  double optimiser_ms = 0.0;      ///< total time in the background optimiser
  std::string optimiser_message;  ///< of the last optimisation
  /// The confirmed loops against the input's ground truth, if it has one (report.json
  /// loop_closure.against_ground_truth; the summary's loop line).
  std::optional<eval::RelativePoseCheck> loop_truth;
  std::string loop_truth_reference;
  /// suma odometry: the LCM side's counters (report.json "deployment"; empty for suma run).
  std::vector<std::pair<std::string, std::int64_t>> deployment;
  std::string georeference;          ///< one line: the georeferencing's result, or why there is none
  std::size_t scans_in_input = 0;    ///< scans the run was to process (suma run: the input's, or --max-scans)
  int stop_signal = 0;               ///< SIGINT / SIGTERM that cut the run short; 0: it ran to the end
  std::vector<std::string> outputs;  ///< the files written (report.json's "outputs")
};

/// Adds scan `r` to the summary: wall and GPU stage times, tracking status counts, host surfels.
void summarize(RunSummary& s, const pipeline::ScanResult& r);
/// A warning for the report and the terminal (once each).
void warn(RunSummary& summary, const std::string& w);

/// The map-capacity warnings, once each per run.
class CapacityWarnings {
 public:
  /// loop_search_radius_m: a return deferred nearer than this to the sensor is warned about (the
  /// loop closer's candidate could be among them); farther ones are counted in the report only.
  CapacityWarnings(std::uint32_t capacity, double loop_search_radius_m);
  void check(RunSummary& summary, const pipeline::ScanResult& r);

 private:
  std::string capacity_;
  double loop_search_radius_m_;
  bool warned_capacity_ = false, warned_return_ = false;
};

/// The in-process optimiser's figures for the report.
void summarizeOptimiser(RunSummary& summary, const pipeline::OptimiserLink& graph);
/// georef.json's reason and the summary's line for online GNSS factors (cmd_run.cpp).
std::string describeOnlineGnss(const pipeline::OnlineGnssStats& s);
/// The confirmed loops of `summary.loops` against the reference that serves relative poses best
/// (KITTI odometry poses, else the INS solution, else the first): summary.loop_truth.
void checkLoopsAgainstTruth(RunSummary& summary, const std::vector<GroundTruth>& references);
/// Poses (three conventions; cam0 only with T_cam0_velo), the references, map, top view, timing.svg
/// and report.json; `after_map` (suma run: the georeferenced outputs) runs once map.ply is written,
/// before report.json.
/// Every file is written through `out` (NAME.tmp, renamed when complete), report.json last.
void writeOutputs(OutputDir& out, const Trajectory& trajectory,
                  const std::optional<Eigen::Isometry3d>& T_cam0_velo,
                  const std::vector<GroundTruth>& references, const pipeline::SumaPipeline& suma,
                  const gpu::Context& ctx, RunSummary& summary,
                  const std::function<void(OutputDir&)>& after_map = {});
/// The georeferenced outputs of a run (suma run: the input's fixes; suma odometry: those received
/// as gnss_t), after map.ply is written: gnss_fixes.csv and what suma export writes, staged in
/// georef.tmp/ and moved in when complete. No fixes, or fixes that cannot georeference the run:
/// summary.georeference says why (the latter also as a warning), and nothing claims a CRS.
void georeferenceRun(OutputDir& out, const std::vector<GnssFix>& fixes,
                     const std::optional<Eigen::Isometry3d>& T_sensor_gnss, const GeoExportOptions& options,
                     RunSummary& summary);
/// "<command>: N scans (...) on DEVICE", the median / p95 and the output directory on stdout.
void printSummary(const std::string& command, const RunSummary& summary);

void writeReportJson(const std::string& path, const RunSummary& s);
/// report.json through `out`, listing out's files and itself (summary.outputs); the last file written.
void writeReport(OutputDir& out, RunSummary& summary);

/// Adds scan `r` to s.timing (wall ms, each stage's GPU ms, 0 where it did not run; surfels).
void addTiming(RunSummary& s, const pipeline::ScanResult& r);
/// timing.svg: s.timing with a title naming the input, device and median / p95 (nothing for no scans).
void writeTimingSvg(const std::string& path, const RunSummary& s);

/// "[#####.....] 123/4000 12.3 Hz" on stderr when it is a terminal; nothing otherwise.
class Progress {
 public:
  explicit Progress(std::size_t total);
  void update(std::size_t done, double hz);
  void finish();

 private:
  std::size_t total_;
  bool tty_;
};

/// Peak resident set size of this process, MiB.
double peakRssMib();
/// Resident set size now (MiB; 0 where /proc is not available).
double currentRssMib();

}  // namespace suma::cli
