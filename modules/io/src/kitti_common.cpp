#include "kitti_common.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "suma/core/errors.hpp"
#include "suma/core/sensor.hpp"
#include "suma/io/kitti_bin.hpp"

namespace suma::io::detail {

namespace fs = std::filesystem;

std::vector<std::string> readLines(const std::string& path, const std::string& what_file) {
  std::ifstream in(path);
  if (!in) throw InputError(path, InputError::kNoFrame, "cannot open " + what_file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  return lines;
}

std::vector<double> parseNumbers(const std::string& line, const std::string& path, std::size_t line_no,
                                 std::int64_t frame) {
  std::vector<double> out;
  const char* p = line.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) {
      throw InputError(path, frame,
                       "line " + std::to_string(line_no + 1) + ": not a finite number near '" +
                           std::string(p).substr(0, 20) + "'");
    }
    out.push_back(v);
    p = end;
  }
  return out;
}

double parseKittiRawTime(const std::string& text, const std::string& path, std::size_t line_no) {
  int y, mo, d, h, mi;
  char frac_text[32] = {};
  int sec = 0;
  if (std::sscanf(text.c_str(), "%d-%d-%d %d:%d:%d.%31[0-9]", &y, &mo, &d, &h, &mi, &sec, frac_text) < 6) {
    throw InputError(path, static_cast<std::int64_t>(line_no),
                     "line " + std::to_string(line_no + 1) +
                         ": expected 'YYYY-MM-DD hh:mm:ss.fffffffff', got '" + text + "'");
  }
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = sec;
  const double whole = static_cast<double>(timegm(&tm));
  const double frac = frac_text[0] ? std::strtod((std::string("0.") + frac_text).c_str(), nullptr) : 0.0;
  return whole + frac;
}

Eigen::Isometry3d isometryFrom3x4(const std::vector<double>& v, const std::string& path,
                                  std::size_t line_no) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (Eigen::Index r = 0; r < 3; ++r) {
    for (Eigen::Index c = 0; c < 3; ++c) R(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    t[r] = v[static_cast<std::size_t>(4 * r + 3)];
  }
  const double err = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || R.determinant() < 0.0) {
    throw InputError(path, static_cast<std::int64_t>(line_no),
                     "line " + std::to_string(line_no + 1) +
                         ": the 3x3 part is not a rotation (|R R^T - I| = " + std::to_string(err) + ")");
  }
  // Re-orthonormalise (files carry 6-7 significant digits).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = t;
  return T;
}

std::vector<double> calibValues(const std::string& path, const std::string& key, std::size_t count) {
  const auto lines = readLines(path, "calibration file (KITTI)");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.compare(0, key.size() + 1, key + ":") != 0) continue;
    auto v = parseNumbers(l.substr(key.size() + 1), path, i, InputError::kNoFrame);
    if (v.size() != count) {
      throw InputError(
          path, static_cast<std::int64_t>(i),
          "'" + key + ":' has " + std::to_string(v.size()) + " values, expected " + std::to_string(count));
    }
    return v;
  }
  throw InputError(path, InputError::kNoFrame, "no '" + key + ":' line in the calibration file");
}

void applyVerticalCorrection(Scan& scan, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  for (Point& p : scan.points) {
    // Rotate within the vertical plane through the point: r_xy -> r_xy c - z s, z -> r_xy s + z c.
    const double rxy = std::hypot(p.x, p.y);
    if (rxy < 1e-9) continue;
    const double new_rxy = rxy * c - p.z * s;
    const double new_z = rxy * s + p.z * c;
    p.x = static_cast<float>(p.x * new_rxy / rxy);
    p.y = static_cast<float>(p.y * new_rxy / rxy);
    p.z = static_cast<float>(new_z);
  }
}

Scan readSourceScan(const std::string& file, std::size_t frame, double timestamp_s, double correction_deg) {
  Scan s = readKittiBin(file, static_cast<std::int64_t>(frame));
  if (s.points.empty()) {
    throw InputError(file, static_cast<std::int64_t>(frame), "empty scan (0 points): nothing to register");
  }
  s.timestamp_s = timestamp_s;
  if (correction_deg != 0.0) applyVerticalCorrection(s, correction_deg * M_PI / 180.0);
  return s;
}

void KittiScanSource::readSensorFile(const std::string& dir) {
  const fs::path path = fs::path(dir) / "sensor.txt";
  if (!fs::exists(path)) return;
  const std::string file = path.string();
  std::optional<std::string> sensor;
  std::optional<double> offset;
  const auto lines = readLines(file, "sensor.txt (suma sim: sensor and elevation offset)");
  auto lineNo = [](std::size_t i) { return "line " + std::to_string(i + 1) + ": "; };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    const std::string key = colon == std::string::npos ? line : line.substr(0, colon);
    std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    if (key == "sensor") {
      const auto names = SensorGeometry::presetNames();
      if (std::find(names.begin(), names.end(), value) == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        throw InputError(file, InputError::kNoFrame,
                         lineNo(i) + "sensor '" + value + "' is not a sensor preset (" + known + ")");
      }
      sensor = value;
    } else if (key == "elevation_offset_deg") {
      const auto v = parseNumbers(value, file, i, InputError::kNoFrame);
      if (v.size() != 1 || !(std::abs(v[0]) <= 5.0)) {
        throw InputError(file, InputError::kNoFrame,
                         lineNo(i) + "elevation_offset_deg: expected one number of degrees within +-5");
      }
      offset = v[0];
    } else {
      throw InputError(
          file, InputError::kNoFrame,
          lineNo(i) + "expected 'sensor: NAME' or 'elevation_offset_deg: DEG', got '" + line + "'");
    }
  }
  if (!sensor || !offset) {
    throw InputError(file, InputError::kNoFrame, "needs both 'sensor: NAME' and 'elevation_offset_deg: DEG'");
  }
  elevation_offset_deg_ = *offset;
  hint_ = SensorHint{*sensor, "suma sim's " + file};
}

void checkMonotonic(const std::vector<double>& t, const std::string& path) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] < t[i - 1]) {
      throw InputError(
          path, static_cast<std::int64_t>(i),
          "timestamp goes backwards (" + std::to_string(t[i]) + " after " + std::to_string(t[i - 1]) + ")");
    }
  }
}

}  // namespace suma::io::detail
