#include "suma/eval/report_html.hpp"

#include <fstream>
#include <sstream>

#include "suma/core/errors.hpp"
#include "svg_common.hpp"

namespace suma::eval {

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool readFile(const std::string& path, std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  bytes = s.str();
  return static_cast<bool>(in) || in.eof();
}

const char* kStyle =
    "body{font-family:sans-serif;margin:24px;max-width:1320px;color:#222}"
    "table{border-collapse:collapse}td{padding:3px 14px 3px 0;vertical-align:top}"
    "td:first-child{color:#555}figure{margin:18px 0}img{max-width:100%;border:1px solid #ccc}"
    "figcaption{color:#555;font-size:90%}pre{background:#f4f4f4;padding:10px;overflow-x:auto;font-size:85%}"
    ".note{color:#a30}";

}  // namespace

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += k[v >> 6 & 63];
    out += k[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 |
                       (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += two ? k[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string htmlReport(const HtmlReport& r) {
  using svg::xmlEscape;
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << xmlEscape(r.title)
    << "</title><style>" << kStyle << "</style></head><body>\n<h1>" << xmlEscape(r.title)
    << "</h1>\n<table>\n";
  for (const auto& [label, value] : r.numbers)
    o << "<tr><td>" << xmlEscape(label) << "</td><td>" << xmlEscape(value) << "</td></tr>\n";
  o << "</table>\n";
  for (const auto& n : r.notes) o << "<p class=\"note\">" << xmlEscape(n) << "</p>\n";
  for (const auto& f : r.figures) {
    std::string bytes;
    const bool svg_file = endsWith(f.path, ".svg");
    if (!readFile(f.path, bytes) || bytes.empty()) {
      o << "<p class=\"note\">" << xmlEscape(f.title) << ": not made (" << xmlEscape(f.path) << ")</p>\n";
      continue;
    }
    o << "<figure><h2>" << xmlEscape(f.title) << "</h2><img alt=\"" << xmlEscape(f.title)
      << "\" src=\"data:" << (svg_file ? "image/svg+xml" : "image/png") << ";base64," << base64(bytes)
      << "\">";
    if (!f.caption.empty()) o << "<figcaption>" << xmlEscape(f.caption) << "</figcaption>";
    o << "</figure>\n";
  }
  if (!r.report_json.empty())
    o << "<h2>report.json</h2><details><summary>every number of the run</summary><pre>"
      << xmlEscape(r.report_json) << "</pre></details>\n";
  o << "</body></html>\n";
  return o.str();
}

void writeHtmlReport(const std::string& path, const HtmlReport& report) {
  std::ofstream out(path, std::ios::binary);
  out << htmlReport(report);
  if (!out) throw InputError(path, InputError::kNoFrame, "cannot write the HTML report");
}

}  // namespace suma::eval
