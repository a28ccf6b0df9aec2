#include "svg_common.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "suma/core/errors.hpp"

namespace suma::eval::svg {

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string fmt(const char* format, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

double niceLength(double extent) {
  const double target = extent / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (const double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

std::string open(double width, double height) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt("%.0f", width) + "\" height=\"" +
         fmt("%.0f", height) + "\" font-family=\"sans-serif\" font-size=\"13\">\n" +
         "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

void writeFile(const std::string& path, const std::string& document, const char* what) {
  std::ofstream out(path);
  if (!out)
    throw InputError(path, InputError::kNoFrame, std::string("cannot open the ") + what + " for writing");
  out << document;
  out.close();
  if (!out) throw InputError(path, InputError::kNoFrame, std::string("writing the ") + what + " failed");
}

}  // namespace suma::eval::svg
