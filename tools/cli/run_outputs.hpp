#pragma once
// The files `suma run` writes, and its progress line.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "suma/eval/timing_plot.hpp"
#include "suma/loop/loop_closer.hpp"
#include "suma/pipeline/suma_pipeline.hpp"

namespace suma::cli {

/// stats.csv: one row per input scan.
class StatsCsv {
 public:
  explicit StatsCsv(const std::string& path);
  ~StatsCsv();
  void write(const pipeline::ScanResult& r);

 private:
  std::FILE* f_;
  std::string path_;
};

struct RunSummary {
  std::string input, device, driver, output_dir;
  std::size_t frames = 0, skipped = 0;
  std::vector<double> wall_ms;
  std::vector<std::pair<std::string, std::vector<double>>> gpu_ms;  ///< per stage over scans
  eval::TimingPlotInput timing;  ///< every scan's wall and stage times and surfels, for timing.svg
  double peak_rss_mib = 0.0;
  double peak_rss_before_export_mib = 0.0;  ///< the run itself, without writing map.ply / map_top.png
  double spill_file_mib = 0.0;              ///< the host store's spill file at the end (decision 37)
  std::size_t map_surfels = 0;
  std::uint64_t host_surfels_peak = 0;  ///< most surfels held in host memory (outside the active area)
  std::vector<std::string> warnings;
  std::size_t lost = 0, recovered = 0, degenerate = 0;
  bool loops_enabled = false;
  std::vector<loop::LoopEvent> loops;
  std::size_t loop_edges = 0;
  std::size_t optimisations = 0;
  double optimiser_ms = 0.0;      ///< total time in the background optimiser
  std::string optimiser_message;  ///< of the last optimisation
  std::string georeference;       ///< one line: the georeferencing's result, or why there is none
};

void writeReportJson(const std::string& path, const RunSummary& s);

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
