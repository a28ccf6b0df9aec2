#include "suma/io/gnss_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "suma/core/errors.hpp"

namespace suma::io {

namespace {

constexpr const char* kTransformKey = "# T_sensor_gnss:";

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

/// NaN for an empty field (not reported); InputError for text that is not a number.
double number(const std::string& text, const std::string& path, std::size_t line, const std::string& column) {
  const std::string t = trim(text);
  if (t.empty()) return NAN;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) {
    throw InputError(path, static_cast<std::int64_t>(line),
                     "column " + column + ": '" + t + "' is not a number");
  }
  return v;
}

int integer(const std::string& text, const std::string& path, std::size_t line, const std::string& column) {
  const double v = number(text, path, line, column);
  if (std::isnan(v)) return -1;
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    throw InputError(path, static_cast<std::int64_t>(line),
                     "column " + column + ": '" + trim(text) + "' is not an integer");
  }
  return static_cast<int>(v);
}

}  // namespace

GnssCsv readGnssCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, InputError::kNoFrame, "cannot open the GNSS fixes (CSV)");
  GnssCsv out;
  std::map<std::string, std::size_t> column;
  std::string line;
  std::size_t line_no = 0, fields = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    if (line.rfind(kTransformKey, 0) == 0) {
      std::istringstream v(line.substr(std::string(kTransformKey).size()));
      std::vector<double> m;
      for (double x; v >> x;) m.push_back(x);
      if (m.size() != 12 || !v.eof()) {
        throw InputError(path, static_cast<std::int64_t>(line_no), "T_sensor_gnss needs 12 numbers (3x4)");
      }
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) T.linear()(r, c) = m[4 * r + c];
        T.translation()[r] = m[4 * r + 3];
      }
      if ((T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6) {
        throw InputError(path, static_cast<std::int64_t>(line_no), "T_sensor_gnss is not a rotation");
      }
      out.T_sensor_gnss = T;
      continue;
    }
    if (line[0] == '#') continue;
    const auto f = splitCsv(line);
    if (column.empty()) {
      for (std::size_t i = 0; i < f.size(); ++i) column[trim(f[i])] = i;
      for (const char* required : {"time_s", "lat_deg", "lon_deg", "alt_m"}) {
        if (!column.count(required)) {
          throw InputError(path, static_cast<std::int64_t>(line_no),
                           std::string("the header has no column '") + required +
                               "' (needs time_s, lat_deg, lon_deg, alt_m)");
        }
      }
      fields = f.size();
      continue;
    }
    if (f.size() != fields) {
      throw InputError(path, static_cast<std::int64_t>(line_no),
                       std::to_string(f.size()) + " fields, the header has " + std::to_string(fields));
    }
    auto num = [&](const char* name) {
      const auto it = column.find(name);
      return it == column.end() ? NAN : number(f[it->second], path, line_no, name);
    };
    auto integ = [&](const char* name) {
      const auto it = column.find(name);
      return it == column.end() ? -1 : integer(f[it->second], path, line_no, name);
    };
    GnssFix g;
    g.timestamp_s = num("time_s");
    if (!std::isfinite(g.timestamp_s)) {
      throw InputError(path, static_cast<std::int64_t>(line_no), "time_s must be a finite number");
    }
    g.latitude_deg = num("lat_deg");
    g.longitude_deg = num("lon_deg");
    g.altitude_m = num("alt_m");
    g.horizontal_accuracy_m = num("horizontal_accuracy_m");
    g.vertical_accuracy_m = num("vertical_accuracy_m");
    g.quality = integ("quality");
    g.hdop = num("hdop");
    g.num_satellites = integ("num_satellites");
    g.fix_mode = integ("fix_mode");
    g.roll_rad = num("roll_rad");
    g.pitch_rad = num("pitch_rad");
    out.fixes.push_back(g);
  }
  if (column.empty()) throw InputError(path, InputError::kNoFrame, "no header line (an empty file?)");
  return out;
}

void writeGnssCsv(const std::string& path, const std::vector<GnssFix>& fixes,
                  const std::optional<Eigen::Isometry3d>& T_sensor_gnss) {
  std::ofstream out(path);
  if (!out)
    throw InputError(path, InputError::kNoFrame, "cannot write (check the directory and permissions)");
  out << std::setprecision(17);
  if (T_sensor_gnss) {
    out << kTransformKey;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out << " " << T_sensor_gnss->linear()(r, c);
      out << " " << T_sensor_gnss->translation()[r];
    }
    out << "\n";
  }
  out << "time_s,lat_deg,lon_deg,alt_m,horizontal_accuracy_m,vertical_accuracy_m,quality,hdop,num_satellites,"
         "fix_mode,roll_rad,pitch_rad\n";
  auto d = [&](double v) -> std::ostream& {
    if (!std::isnan(v)) out << v;
    return out;
  };
  auto i = [&](int v) -> std::ostream& {
    if (v >= 0) out << v;
    return out;
  };
  for (const GnssFix& g : fixes) {
    out << g.timestamp_s << ",";
    d(g.latitude_deg) << ",";
    d(g.longitude_deg) << ",";
    d(g.altitude_m) << ",";
    d(g.horizontal_accuracy_m) << ",";
    d(g.vertical_accuracy_m) << ",";
    i(g.quality) << ",";
    d(g.hdop) << ",";
    i(g.num_satellites) << ",";
    i(g.fix_mode) << ",";
    d(g.roll_rad) << ",";
    d(g.pitch_rad) << "\n";
  }
  out.close();  // a full disk shows only when the buffer is written
  if (!out) throw InputError(path, InputError::kNoFrame, "write error (disk full or not writable?)");
}

}  // namespace suma::io
