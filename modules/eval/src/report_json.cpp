// The JSON report of `suma eval`, written by hand (no JSON library): a fixed, flat schema (docs/eval.md).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "suma/eval/report.hpp"

namespace suma::eval {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string lengthRows(const SegmentMetric& m) {
  std::string s;
  for (const LengthRow& row : m.per_length) {
    s += std::string(s.empty() ? "" : ",\n") + "      {\"length_m\": " + num(row.length_m) +
         ", \"segments\": " + std::to_string(row.segments) +
         ", \"t_err_percent\": " + num(SegmentMetric::percent(row.t_err)) +
         ", \"r_err_deg_per_100m\": " + num(SegmentMetric::degPer100m(row.r_err)) + "}";
  }
  return s;
}

std::string lengths(const SegmentOptions& o) {
  std::string s;
  for (double l : o.lengths_m) s += (s.empty() ? "" : ", ") + num(l);
  return "[" + s + "]";
}

}  // namespace

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string formatJson(const EvalReport& r) {
  const SegmentMetric& m = r.segments;
  const AteResult& a = r.ate;
  std::ostringstream o;
  o << "{\n"
    << "  \"est\": " << jsonString(r.est_name) << ",\n"
    << "  \"gt\": " << jsonString(r.gt_name) << ",\n"
    << "  \"format\": " << jsonString(r.format) << ",\n"
    << "  \"est_poses\": " << r.est_total << ",\n  \"gt_poses\": " << r.gt_total
    << ",\n  \"pairs\": " << r.pairs << ",\n"
    << "  \"paired_by\": " << jsonString(r.by_timestamp ? "timestamp" : "index") << ",\n"
    << "  \"max_dt_s\": " << (r.by_timestamp ? num(r.max_dt_s) : "null") << ",\n"
    << "  \"path_length_m\": " << num(r.drift.path_length_m) << ",\n"
    << "  \"kitti\": {\n"
    << "    \"lengths_m\": " << lengths(m.options) << ",\n    \"step\": " << m.options.step << ",\n"
    << "    \"segments\": " << m.segments.size() << ",\n"
    << "    \"t_err_percent\": " << num(SegmentMetric::percent(m.t_err)) << ",\n"
    << "    \"r_err_deg_per_100m\": " << num(SegmentMetric::degPer100m(m.r_err)) << ",\n"
    << "    \"t_err_xyz_percent\": [" << num(SegmentMetric::percent(m.t_err_xyz.x())) << ", "
    << num(SegmentMetric::percent(m.t_err_xyz.y())) << ", " << num(SegmentMetric::percent(m.t_err_xyz.z()))
    << "],\n"
    << "    \"per_length\": [\n"
    << lengthRows(m) << "\n    ]\n  },\n"
    << "  \"ate\": {\n    \"alignment\": " << jsonString(alignmentName(a.alignment)) << ",\n"
    << "    \"scale\": " << num(a.est_to_gt.scale) << ",\n"
    << "    \"rmse_m\": " << num(a.rmse_m) << ",\n    \"mean_m\": " << num(a.mean_m) << ",\n"
    << "    \"median_m\": " << num(a.median_m) << ",\n    \"max_m\": " << num(a.max_m) << "\n  },\n"
    << "  \"drift\": {\n    \"end_m\": " << num(r.drift.end_error_m) << ",\n"
    << "    \"percent_of_path\": " << num(r.drift.percent()) << ",\n"
    << "    \"path_length_m\": " << num(r.drift.path_length_m) << "\n  }\n"
    << "}\n";
  return o.str();
}

}  // namespace suma::eval
