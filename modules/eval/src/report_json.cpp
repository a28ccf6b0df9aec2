// The JSON report of `suma eval`, written by hand (no JSON library): a fixed, flat schema (docs/eval.md).
#include <sstream>

#include "suma/core/json.hpp"
#include "suma/eval/report.hpp"

namespace suma::eval {

namespace {

std::string lengthRows(const SegmentMetric& m) {
  std::string s;
  for (const LengthRow& row : m.per_length) {
    s += std::string(s.empty() ? "" : ",\n") + "      {\"length_m\": " + jsonNumber(row.length_m) +
         ", \"segments\": " + std::to_string(row.segments) +
         ", \"t_err_percent\": " + jsonNumber(SegmentMetric::percent(row.t_err)) +
         ", \"r_err_deg_per_100m\": " + jsonNumber(SegmentMetric::degPer100m(row.r_err)) + "}";
  }
  return s;
}

std::string lengths(const SegmentOptions& o) {
  std::string s;
  for (double l : o.lengths_m) s += (s.empty() ? "" : ", ") + jsonNumber(l);
  return "[" + s + "]";
}

}  // namespace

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
    << "  \"max_dt_s\": " << (r.by_timestamp ? jsonNumber(r.max_dt_s) : "null") << ",\n"
    << "  \"path_length_m\": " << jsonNumber(r.drift.path_length_m) << ",\n"
    << "  \"kitti\": {\n"
    << "    \"lengths_m\": " << lengths(m.options) << ",\n    \"step\": " << m.options.step << ",\n"
    << "    \"segments\": " << m.segments.size() << ",\n"
    << "    \"t_err_percent\": " << jsonNumber(SegmentMetric::percent(m.t_err)) << ",\n"
    << "    \"r_err_deg_per_100m\": " << jsonNumber(SegmentMetric::degPer100m(m.r_err)) << ",\n"
    << "    \"t_err_xyz_percent\": [" << jsonNumber(SegmentMetric::percent(m.t_err_xyz.x())) << ", "
    << jsonNumber(SegmentMetric::percent(m.t_err_xyz.y())) << ", "
    << jsonNumber(SegmentMetric::percent(m.t_err_xyz.z())) << "],\n"
    << "    \"per_length\": [\n"
    << lengthRows(m) << "\n    ]\n  },\n"
    << "  \"ate\": {\n    \"alignment\": " << jsonString(alignmentName(a.alignment)) << ",\n"
    << "    \"scale\": " << jsonNumber(a.est_to_gt.scale) << ",\n"
    << "    \"rmse_m\": " << jsonNumber(a.rmse_m) << ",\n    \"mean_m\": " << jsonNumber(a.mean_m) << ",\n"
    << "    \"median_m\": " << jsonNumber(a.median_m) << ",\n    \"max_m\": " << jsonNumber(a.max_m)
    << "\n  },\n"
    << "  \"drift\": {\n    \"end_m\": " << jsonNumber(r.drift.end_error_m) << ",\n"
    << "    \"percent_of_path\": " << jsonNumber(r.drift.percent()) << ",\n"
    << "    \"path_length_m\": " << jsonNumber(r.drift.path_length_m) << "\n  }\n"
    << "}\n";
  return o.str();
}

}  // namespace suma::eval
