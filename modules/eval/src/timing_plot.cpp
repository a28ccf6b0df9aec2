#include "suma/eval/timing_plot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "suma/core/errors.hpp"
#include "svg_common.hpp"

namespace suma::eval {

namespace {

using svg::fmt;
using svg::xmlEscape;

constexpr double kWidth = 960.0;
constexpr double kLeft = 70.0;  // room for the tick labels
constexpr double kRight = 30.0;
constexpr double kTitle = 34.0;
constexpr double kLegendRow = 18.0;
constexpr double kGap = 46.0;  // below a panel: the scan axis labels
constexpr double kMsHeight = 300.0;
constexpr double kCountHeight = 170.0;
constexpr const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr std::size_t kColourCount = sizeof(kColours) / sizeof(kColours[0]);

double finite(double v) { return std::isfinite(v) ? v : 0.0; }

/// One panel: series over the scan index, y from 0 to a rounded-up maximum, grid and tick labels.
class Panel {
 public:
  Panel(double top, double height, std::size_t scans, double max_value, const std::vector<double>& xs,
        std::string x_label)
      : top_(top), height_(height), scans_(scans), xs_(xs), x_label_(std::move(x_label)) {
    const double m = max_value > 0.0 ? max_value : 1.0;
    step_ = svg::niceLength(m);
    y_max_ = std::ceil(m / step_) * step_;
  }
  double x(std::size_t i) const {
    const double w = kWidth - kLeft - kRight;
    if (!xs_.empty()) return kLeft + w * (finite(xs_[i]) - xs_.front()) / xSpan();
    return scans_ > 1 ? kLeft + w * static_cast<double>(i) / static_cast<double>(scans_ - 1) : kLeft + w / 2;
  }
  double y(double v) const { return top_ + height_ - height_ * finite(v) / y_max_; }

  /// Frame, horizontal grid lines with labels (values divided by `unit`), scan ticks below.
  std::string axes(const std::string& y_label, double unit) const {
    std::ostringstream o;
    const double right = kWidth - kRight, bottom = top_ + height_;
    for (double v = 0.0; v <= y_max_ * (1 + 1e-9); v += step_) {
      o << "<line x1=\"" << kLeft << "\" y1=\"" << fmt("%.2f", y(v)) << "\" x2=\"" << right << "\" y2=\""
        << fmt("%.2f", y(v)) << "\" stroke=\"#dddddd\"/><text x=\"" << kLeft - 6 << "\" y=\""
        << fmt("%.2f", y(v) + 4) << "\" text-anchor=\"end\">" << fmt("%g", v / unit) << "</text>\n";
    }
    const double last = xs_.empty() ? (scans_ > 0 ? static_cast<double>(scans_ - 1) : 0.0) : xSpan();
    const double scan_step =
        last > 0 ? (xs_.empty() ? std::max(1.0, svg::niceLength(last)) : svg::niceLength(last)) : 1.0;
    for (double s = 0.0; s <= last + 1e-9; s += scan_step) {
      const double w = kWidth - kLeft - kRight;
      const double px = xs_.empty() ? x(static_cast<std::size_t>(s)) : kLeft + w * s / xSpan();
      o << "<line x1=\"" << fmt("%.2f", px) << "\" y1=\"" << bottom << "\" x2=\"" << fmt("%.2f", px)
        << "\" y2=\"" << bottom + 5 << "\" stroke=\"black\"/><text x=\"" << fmt("%.2f", px) << "\" y=\""
        << bottom + 19 << "\" text-anchor=\"middle\">" << fmt("%.0f", s) << "</text>\n";
    }
    o << "<rect x=\"" << kLeft << "\" y=\"" << top_ << "\" width=\"" << right - kLeft << "\" height=\""
      << height_ << "\" fill=\"none\" stroke=\"black\"/>\n"
      << "<text x=\"" << kLeft << "\" y=\"" << top_ - 6 << "\">" << xmlEscape(y_label)
      << "</text>\n<text x=\"" << right << "\" y=\"" << bottom + 36 << "\" text-anchor=\"end\">"
      << xmlEscape(x_label_) << "</text>\n";
    return o.str();
  }

  std::string polyline(const PlotSeries& s, const char* colour, double width) const {
    std::ostringstream o;
    o << "<polyline data-series=\"" << xmlEscape(s.label) << "\" fill=\"none\" stroke=\"" << colour
      << "\" stroke-width=\"" << width << "\" stroke-linejoin=\"round\" points=\"";
    for (std::size_t i = 0; i < s.values.size(); ++i) {
      o << (i ? " " : "") << fmt("%.2f", x(i)) << "," << fmt("%.2f", y(s.values[i]));
    }
    o << "\"/>\n";
    return o.str();
  }

  /// The area between the cumulative sums `below` and `below + s` (which it then holds).
  std::string area(const PlotSeries& s, std::vector<double>& below, const char* colour) const {
    std::ostringstream o;
    o << "<polygon data-series=\"" << xmlEscape(s.label) << "\" fill=\"" << colour
      << "\" fill-opacity=\"0.75\" stroke=\"none\" points=\"";
    for (std::size_t i = 0; i < s.values.size(); ++i)
      o << (i ? " " : "") << fmt("%.2f", x(i)) << "," << fmt("%.2f", y(below[i] + finite(s.values[i])));
    for (std::size_t i = s.values.size(); i-- > 0;)
      o << " " << fmt("%.2f", x(i)) << "," << fmt("%.2f", y(below[i]));
    o << "\"/>\n";
    for (std::size_t i = 0; i < s.values.size(); ++i) below[i] += finite(s.values[i]);
    return o.str();
  }

 private:
  double xSpan() const {
    const double span = xs_.empty() ? 0.0 : finite(xs_.back()) - finite(xs_.front());
    return span > 0 ? span : 1.0;
  }
  double top_, height_;
  std::size_t scans_;
  std::vector<double> xs_;
  std::string x_label_;
  double step_ = 1.0, y_max_ = 1.0;
};

double maxOf(const std::vector<PlotSeries>& series) {
  double m = 0.0;
  for (const auto& s : series) {
    for (const double v : s.values) m = std::max(m, finite(v));
  }
  return m;
}

/// A row of legend entries (line and label) at height y.
std::string legendRow(const std::vector<std::pair<std::string, const char*>>& entries, double y) {
  std::ostringstream o;
  double x = kLeft;
  for (const auto& [label, colour] : entries) {
    o << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + 24 << "\" y2=\"" << y << "\" stroke=\""
      << colour << "\" stroke-width=\"2.5\"/><text x=\"" << x + 30 << "\" y=\"" << y + 4 << "\">"
      << xmlEscape(label) << "</text>\n";
    x += 44 + 7.5 * static_cast<double>(label.size());
  }
  return o.str();
}

const char* colourOf(std::size_t i, bool first_black) {
  if (first_black && i == 0) return "black";
  return kColours[(first_black ? i - 1 : i) % kColourCount];
}

}  // namespace

std::string svgTimingPlot(const TimingPlotInput& in) {
  if (in.ms.empty()) throw Error("timing plot: no series");
  const std::size_t n = in.ms.front().values.size();
  if (n == 0) throw Error("timing plot: no scans");
  for (const auto* set : {&in.ms, &in.counts}) {
    for (const auto& s : *set) {
      if (s.values.size() != n) {
        throw Error("timing plot: series '" + s.label + "' has " + std::to_string(s.values.size()) +
                    " values, expected " + std::to_string(n));
      }
    }
  }
  std::vector<std::pair<std::string, const char*>> ms_legend, count_legend;
  for (std::size_t i = 0; i < in.ms.size(); ++i) ms_legend.emplace_back(in.ms[i].label, colourOf(i, true));
  for (std::size_t i = 0; i < in.counts.size(); ++i)
    count_legend.emplace_back(in.counts[i].label, colourOf(i, true));

  const double ms_top = kTitle + kLegendRow + 22;
  if (!in.x.empty() && in.x.size() != n)
    throw Error("timing plot: " + std::to_string(in.x.size()) + " x values, expected " + std::to_string(n));
  double ms_max = maxOf(in.ms);
  if (in.stacked) {
    std::vector<double> sum(n, 0.0);
    for (std::size_t i = 1; i < in.ms.size(); ++i)
      for (std::size_t k = 0; k < n; ++k) sum[k] += finite(in.ms[i].values[k]);
    for (const double v : sum) ms_max = std::max(ms_max, v);
  }
  const Panel ms(ms_top, kMsHeight, n, ms_max, in.x, in.x_label);
  double height = ms_top + kMsHeight + kGap;
  std::ostringstream body;
  body << "<text x=\"" << kLeft << "\" y=\"22\" font-size=\"15\">" << xmlEscape(in.title) << "</text>\n"
       << legendRow(ms_legend, kTitle + 8) << ms.axes(in.ms_label, 1.0);
  if (in.stacked) {
    std::vector<double> below(n, 0.0);
    for (std::size_t i = 1; i < in.ms.size(); ++i) body << ms.area(in.ms[i], below, colourOf(i, true));
    body << ms.polyline(in.ms[0], colourOf(0, true), 1.8);
  } else {
    for (std::size_t i = 0; i < in.ms.size(); ++i)
      body << ms.polyline(in.ms[i], colourOf(i, true), i ? 1.2 : 1.8);
  }
  if (!in.counts.empty()) {
    const double top = height + kLegendRow + 22;
    const double max_count = maxOf(in.counts);
    const double unit = max_count >= 1e6 ? 1e6 : max_count >= 1e3 ? 1e3 : 1.0;
    const char* suffix = unit == 1e6 ? " (M)" : unit == 1e3 ? " (k)" : "";
    const Panel counts(top, kCountHeight, n, max_count, in.x, in.x_label);
    body << legendRow(count_legend, height + 8) << counts.axes(in.counts_label + suffix, unit);
    for (std::size_t i = 0; i < in.counts.size(); ++i)
      body << counts.polyline(in.counts[i], colourOf(i, true), i ? 1.2 : 1.8);
    height = top + kCountHeight + kGap;
  }
  return svg::open(kWidth, height) + body.str() + "</svg>\n";
}

void writeTimingPlot(const std::string& path, const TimingPlotInput& input) {
  svg::writeFile(path, svgTimingPlot(input), "timing plot");
}

}  // namespace suma::eval
