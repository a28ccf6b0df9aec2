#pragma once
// report.html: one self-contained page per run (every picture embedded as a data: URI, no file
// beside it needed), the run's headline numbers, its pictures and the whole report.json.
#include <string>
#include <utility>
#include <vector>

namespace suma::eval {

struct HtmlFigure {
  std::string title;
  std::string path;     ///< a .png or .svg file, read and embedded; a missing one is listed as missing
  std::string caption;  ///< optional
};

struct HtmlReport {
  std::string title;
  std::vector<std::pair<std::string, std::string>> numbers;  ///< label, value (already formatted)
  std::vector<std::string> notes;                            ///< warnings, one line each
  std::vector<HtmlFigure> figures;
  std::string report_json;  ///< shown whole under the numbers (may be empty)
};

/// RFC 4648 base64 of `bytes`.
std::string base64(const std::string& bytes);

/// The page's HTML.
std::string htmlReport(const HtmlReport& report);

/// Writes htmlReport(...) to `path`; throws InputError if it cannot.
void writeHtmlReport(const std::string& path, const HtmlReport& report);

}  // namespace suma::eval
