#pragma once
// Pieces shared by the SVG writers of this module (svg_plot.cpp, timing_plot.cpp): escaping,
// number formatting, axis steps and writing the document. Internal to the module.
#include <string>

namespace suma::eval::svg {

/// `s` with <, >, & and " escaped for text and attribute values.
std::string xmlEscape(const std::string& s);
/// printf-style formatting of one number.
std::string fmt(const char* format, double v);
/// 1, 2 or 5 times a power of ten, about a fifth of `extent` (> 0): a scale bar or an axis step.
double niceLength(double extent);
/// `<svg ...>` with the common font and a white background (close with "</svg>\n").
std::string open(double width, double height);
/// Writes `document` to `path`; throws InputError naming `what` if it cannot.
void writeFile(const std::string& path, const std::string& document, const char* what);

}  // namespace suma::eval::svg
