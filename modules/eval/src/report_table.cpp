// The human-readable report of `suma eval`.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "suma/eval/report.hpp"

namespace suma::eval {

namespace {

std::string num(double v, const char* fmt = "%.4f") {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string lengthsText(const SegmentOptions& o) {
  std::string s;
  for (double l : o.lengths_m) s += (s.empty() ? "" : ",") + num(l, "%g");
  return s;
}

void segmentsTable(std::ostringstream& out, const EvalReport& r) {
  const SegmentMetric& m = r.segments;
  out << "KITTI odometry metric (devkit): lengths " << lengthsText(m.options)
      << " m, a segment starting every " << m.options.step << " frame(s), errors pooled over all segments\n";
  out << "  length_m  segments   t_err_%  r_err_deg/100m\n";
  char line[128];
  for (const LengthRow& row : m.per_length) {
    std::snprintf(line, sizeof line, "  %8s  %8zu  %8s  %14s\n", num(row.length_m, "%g").c_str(),
                  row.segments, num(SegmentMetric::percent(row.t_err)).c_str(),
                  num(SegmentMetric::degPer100m(row.r_err)).c_str());
    out << line;
  }
  std::snprintf(line, sizeof line, "  %8s  %8zu  %8s  %14s\n", "all", m.segments.size(),
                num(SegmentMetric::percent(m.t_err)).c_str(),
                num(SegmentMetric::degPer100m(m.r_err)).c_str());
  out << line;
  if (!m.segments.empty()) {
    out << "  signed mean error, ground-truth sensor axes at the segment end: x "
        << num(SegmentMetric::percent(m.t_err_xyz.x()), "%+.4f") << " %, y "
        << num(SegmentMetric::percent(m.t_err_xyz.y()), "%+.4f") << " %, z "
        << num(SegmentMetric::percent(m.t_err_xyz.z()), "%+.4f") << " % of the length\n";
  }
  if (m.segments.empty()) {
    out << "  no segment fits: the ground truth travels " << num(r.drift.path_length_m, "%.2f")
        << " m, not more than the shortest length (for short drives use --short)\n";
  }
}

}  // namespace

std::string formatTable(const EvalReport& r) {
  std::ostringstream out;
  out << "estimate:      " << r.est_name << " (" << r.format << ", " << r.est_total << " poses)\n"
      << "ground truth:  " << r.gt_name << " (" << r.gt_total << " poses)\n"
      << "paired:        " << r.pairs << " poses";
  if (r.by_timestamp) {
    out << " by timestamp (max dt " << num(r.max_dt_s, "%g") << " s, largest used "
        << num(r.worst_dt_s, "%.3g") << " s)";
  } else {
    out << " by index";
  }
  out << "\npath length:   " << num(r.drift.path_length_m, "%.3f") << " m (ground truth)\n\n";
  segmentsTable(out, r);
  const AteResult& a = r.ate;
  out << "\nATE (alignment " << alignmentName(a.alignment) << " by positions";
  if (a.alignment == Alignment::kSim3) out << ", scale " << num(a.est_to_gt.scale, "%.6f");
  out << "):\n  rmse " << num(a.rmse_m) << " m   mean " << num(a.mean_m) << " m   median " << num(a.median_m)
      << " m   max " << num(a.max_m) << " m\n";
  out << "\nend-point drift (first poses aligned): " << num(r.drift.end_error_m)
      << " m = " << num(r.drift.percent()) << " % of the path\n";
  return out.str();
}

}  // namespace suma::eval
