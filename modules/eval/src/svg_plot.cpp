#include "suma/eval/svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "suma/core/errors.hpp"
#include "svg_common.hpp"

namespace suma::eval {

namespace {

using svg::fmt;
using svg::niceLength;
using svg::xmlEscape;

constexpr double kPlotPx = 760.0;  // longest side of the plot area
constexpr double kMargin = 50.0;
constexpr double kHeader = 70.0;  // title and legend above the plot

/// Picks the two axes to draw (horizontal, vertical).
std::array<int, 2> axesOf(PlotPlane plane, const std::vector<Eigen::Vector3d>& gt) {
  switch (plane) {
    case PlotPlane::kXY:
      return {0, 1};
    case PlotPlane::kXZ:
      return {0, 2};
    case PlotPlane::kYZ:
      return {1, 2};
    case PlotPlane::kAuto:
      break;
  }
  Eigen::Vector3d lo = gt.front(), hi = gt.front();
  for (const auto& p : gt) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d ext = hi - lo;
  int smallest = 2;  // on ties keep x-y
  for (int a = 1; a >= 0; --a) {
    if (ext[a] < ext[smallest]) smallest = a;
  }
  if (smallest == 0) return {1, 2};
  if (smallest == 1) return {0, 2};
  return {0, 1};
}

/// World (h, v) to pixels, one scale for both axes, v up.
struct Frame {
  double h0, v0, scale, height;
  std::string pt(double h, double v) const {
    return fmt("%.2f", kMargin + (h - h0) * scale) + "," + fmt("%.2f", kHeader + height - (v - v0) * scale);
  }
};

std::string polyline(const std::vector<Eigen::Vector3d>& p, const std::array<int, 2>& ax, const Frame& f,
                     const char* colour) {
  std::string s = "<polyline fill=\"none\" stroke=\"" + std::string(colour) +
                  "\" stroke-width=\"1.5\" stroke-linejoin=\"round\" points=\"";
  for (const auto& x : p) s += f.pt(x[ax[0]], x[ax[1]]) + " ";
  return s + "\"/>\n";
}

std::string legend(const PlotInput& in) {
  std::ostringstream o;
  o << "<text x=\"" << kMargin << "\" y=\"22\" font-size=\"15\">" << xmlEscape(in.title) << "</text>\n";
  const std::pair<const std::string*, const char*> entries[2] = {{&in.gt_label, "black"},
                                                                 {&in.est_label, "#d62728"}};
  double y = 40;
  for (const auto& [label, colour] : entries) {
    o << "<line x1=\"" << kMargin << "\" y1=\"" << y << "\" x2=\"" << kMargin + 30 << "\" y2=\"" << y
      << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/><text x=\"" << kMargin + 38 << "\" y=\"" << y + 4
      << "\">" << xmlEscape(*label) << "</text>\n";
    y += 18;
  }
  return o.str();
}

/// A bar of `bar_m` metres at the bottom left, and which axes the view shows at the bottom right.
std::string scaleBar(double bar_m, double scale, double width, double y, const std::array<int, 2>& ax) {
  const char* names = "xyz";
  std::ostringstream o;
  o << "<line x1=\"" << kMargin << "\" y1=\"" << y << "\" x2=\"" << fmt("%.2f", kMargin + bar_m * scale)
    << "\" y2=\"" << y << "\" stroke=\"black\" stroke-width=\"3\"/>\n"
    << "<text x=\"" << kMargin << "\" y=\"" << y - 6 << "\">" << fmt("%g", bar_m) << " m</text>\n"
    << "<text x=\"" << fmt("%.0f", width - kMargin) << "\" y=\"" << y << "\" text-anchor=\"end\">"
    << names[ax[0]] << " to the right, " << names[ax[1]] << " up (world frame of the ground truth)</text>\n";
  return o.str();
}

}  // namespace

PlotPlane parsePlotPlane(const std::string& name) {
  if (name == "auto") return PlotPlane::kAuto;
  if (name == "xy") return PlotPlane::kXY;
  if (name == "xz") return PlotPlane::kXZ;
  if (name == "yz") return PlotPlane::kYZ;
  throw ConfigError("unknown plot plane '" + name + "' (auto, xy, xz or yz)");
}

std::string svgPlot(const PlotInput& in, PlotPlane plane) {
  if (in.gt.empty()) throw Error("plot: no ground-truth positions");
  const std::array<int, 2> ax = axesOf(plane, in.gt);
  double lo[2] = {in.gt.front()[ax[0]], in.gt.front()[ax[1]]}, hi[2] = {lo[0], lo[1]};
  for (const auto* set : {&in.gt, &in.est}) {
    for (const auto& p : *set) {
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], p[ax[k]]);
        hi[k] = std::max(hi[k], p[ax[k]]);
      }
    }
  }
  const double eh = std::max(hi[0] - lo[0], 1e-3), ev = std::max(hi[1] - lo[1], 1e-3);
  const double scale = kPlotPx / std::max(eh, ev);
  const Frame f{lo[0], lo[1], scale, ev * scale};
  const double width = 2 * kMargin + eh * scale, height = kHeader + ev * scale + 2 * kMargin;
  std::ostringstream o;
  o << svg::open(std::max(width, 420.0), height) << legend(in) << polyline(in.gt, ax, f, "black")
    << polyline(in.est, ax, f, "#d62728");
  const std::string start = f.pt(in.gt.front()[ax[0]], in.gt.front()[ax[1]]);
  const auto comma = start.find(',');
  o << "<circle cx=\"" << start.substr(0, comma) << "\" cy=\"" << start.substr(comma + 1)
    << "\" r=\"4\" fill=\"#2ca02c\"><title>start</title></circle>\n"
    << scaleBar(niceLength(eh), scale, width, height - 18, ax) << "</svg>\n";
  return o.str();
}

void writeSvgPlot(const std::string& path, const PlotInput& input, PlotPlane plane) {
  svg::writeFile(path, svgPlot(input, plane), "plot file");
}

}  // namespace suma::eval
