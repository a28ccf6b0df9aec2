#pragma once
// Per-scan time over a drive as an SVG file (`suma run` writes it as timing.svg): the upper panel
// the milliseconds per scan (wall time and each GPU stage, overlaid), the lower one a count per scan
// (surfels), both over the scan index (or given x values). One polyline per series, one point per
// scan; optionally the stages stacked as areas under the wall time.
#include <string>
#include <vector>

namespace suma::eval {

/// One line of the plot: a value for every scan.
struct PlotSeries {
  std::string label;
  std::vector<double> values;
};

struct TimingPlotInput {
  std::string title;
  std::vector<PlotSeries> ms;      ///< upper panel, milliseconds (the first is drawn black and thicker)
  std::vector<PlotSeries> counts;  ///< lower panel, counts (may be empty: no lower panel)
  std::string counts_label = "surfels";
  std::string ms_label = "ms per scan";  ///< the upper panel's axis
  /// The upper panel's series after the first drawn as stacked areas (each on top of the ones
  /// before it), the first still as a line over them: stage times summing to the wall time.
  bool stacked = false;
  /// Optional x value per scan (e.g. metres travelled, increasing); empty: the scan index.
  std::vector<double> x;
  std::string x_label = "scan";
};

/// The SVG document. Every series must have the same number of values, at least one (else
/// suma::Error); a value that is not finite is drawn as 0.
std::string svgTimingPlot(const TimingPlotInput& input);

/// Writes svgTimingPlot(...) to `path`; throws InputError if it cannot write.
void writeTimingPlot(const std::string& path, const TimingPlotInput& input);

}  // namespace suma::eval
