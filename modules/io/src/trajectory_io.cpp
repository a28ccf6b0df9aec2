// KITTI and TUM trajectory files: writers with full double precision, strict readers.
#include "suma/io/trajectory_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <Eigen/SVD>

#include "suma/core/errors.hpp"

namespace suma::io {

namespace {

constexpr double kRotationTolerance = 1e-3;  // files with 6-7 digits are well inside
constexpr double kOrthonormalAsIs = 1e-12;   // already orthonormal: keep the doubles as read

/// One non-empty line of a file with its 0-based line index.
struct Line {
  std::size_t index;
  std::string text;
};

std::string lineRef(std::size_t index) { return "line " + std::to_string(index + 1) + ": "; }

bool isBlank(const std::string& s) { return s.find_first_not_of(" \t") == std::string::npos; }

bool isComment(const std::string& s) {
  const auto p = s.find_first_not_of(" \t");
  return p != std::string::npos && s[p] == '#';
}

/// The data lines of `path`. Blank lines are skipped at the end always, anywhere when `comments`
/// (TUM, where '#' lines are skipped too); in a KITTI file an inner blank line is an error, since
/// it would shift every later frame index.
std::vector<Line> readDataLines(const std::string& path, bool comments) {
  std::ifstream in(path);
  if (!in) throw InputError(path, InputError::kNoFrame, "cannot open the trajectory file");
  std::vector<Line> lines;
  std::string text;
  std::size_t blank_at = 0;
  bool pending_blank = false;
  for (std::size_t i = 0; std::getline(in, text); ++i) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (isBlank(text) || (comments && isComment(text))) {
      if (!pending_blank) blank_at = i;
      pending_blank = !comments;
      continue;
    }
    if (pending_blank) {
      throw InputError(path, static_cast<std::int64_t>(lines.size()),
                       lineRef(blank_at) + "empty line inside the pose list (one pose per line)");
    }
    lines.push_back({i, text});
  }
  if (lines.empty()) throw InputError(path, InputError::kNoFrame, "empty file: no poses");
  return lines;
}

/// The whitespace-separated numbers of one line; names the bad token otherwise.
std::vector<double> parseValues(const Line& line, const std::string& path, std::size_t frame) {
  std::istringstream tokens(line.text);
  std::vector<double> values;
  std::string tok;
  while (tokens >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    const std::string where =
        lineRef(line.index) + "value " + std::to_string(values.size() + 1) + " '" + tok + "'";
    if (end == tok.c_str() || *end != '\0') {
      throw InputError(path, static_cast<std::int64_t>(frame), where + " is not a number");
    }
    if (!std::isfinite(v)) throw InputError(path, static_cast<std::int64_t>(frame), where + " is NaN or Inf");
    values.push_back(v);
  }
  return values;
}

std::vector<double> parseCount(const Line& line, const std::string& path, std::size_t frame,
                               std::size_t count, const char* layout) {
  std::vector<double> v = parseValues(line, path, frame);
  if (v.size() != count) {
    throw InputError(path, static_cast<std::int64_t>(frame),
                     lineRef(line.index) + "expected " + std::to_string(count) + " values (" + layout +
                         "), got " + std::to_string(v.size()));
  }
  return v;
}

/// R if it is a rotation to within kRotationTolerance (re-orthonormalised when needed), else throws.
Eigen::Matrix3d checkedRotation(const Eigen::Matrix3d& R, const std::string& path, std::size_t frame,
                                std::size_t line_index) {
  const double err = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (!(err <= kRotationTolerance) || det <= 0.0) {
    std::ostringstream msg;
    msg << lineRef(line_index) << "the 3x3 part is not a rotation (max |R R^T - I| = " << err
        << ", det = " << det << "; tolerance " << kRotationTolerance << ")";
    throw InputError(path, static_cast<std::int64_t>(frame), msg.str());
  }
  if (err <= kOrthonormalAsIs) return R;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();  // det > 0 and close to I: no reflection fix needed
}

std::string fmt17(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class Writer {
 public:
  explicit Writer(const std::string& path) : path_(path), out_(path) {
    if (!out_) throw InputError(path_, InputError::kNoFrame, "cannot open for writing");
  }
  void line(const std::vector<double>& values) {
    for (std::size_t i = 0; i < values.size(); ++i) out_ << (i ? " " : "") << fmt17(values[i]);
    out_ << '\n';
  }
  void text(const std::string& s) { out_ << s; }
  void close() {
    out_.close();
    if (!out_) throw InputError(path_, InputError::kNoFrame, "write failed (disk full or not writable?)");
  }

 private:
  std::string path_;
  std::ofstream out_;
};

void checkStrictlyIncreasing(const Trajectory& t, const std::string& path, const std::vector<Line>& lines) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i].timestamp_s > t[i - 1].timestamp_s)) {
      throw InputError(path, static_cast<std::int64_t>(i),
                       lineRef(lines[i].index) + "timestamp " + fmt17(t[i].timestamp_s) +
                           " does not increase (previous " + fmt17(t[i - 1].timestamp_s) + ")");
    }
  }
}

}  // namespace

std::string formatName(TrajectoryFormat format) {
  return format == TrajectoryFormat::kKitti ? "kitti" : "tum";
}

TrajectoryFormat parseFormatName(const std::string& name, const std::string& what) {
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "tum") return TrajectoryFormat::kTum;
  throw InputError(what, InputError::kNoFrame, "unknown trajectory format '" + name + "' (kitti or tum)");
}

Eigen::Isometry3d veloToCam0(const Eigen::Isometry3d& T_world_velo, const Eigen::Isometry3d& T_cam0_velo) {
  return T_cam0_velo * T_world_velo * T_cam0_velo.inverse();
}

void writeKittiPoses(const std::string& path, const Trajectory& trajectory,
                     const KittiWriteOptions& options) {
  Writer w(path);
  for (const StampedPose& p : trajectory) {
    const Eigen::Isometry3d T =
        options.T_cam0_velo ? veloToCam0(p.T_world_sensor, *options.T_cam0_velo) : p.T_world_sensor;
    std::vector<double> v;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) v.push_back(T.matrix()(r, c));
    }
    w.line(v);
  }
  w.close();
}

void writeTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  Writer w(path);
  w.text("# timestamp x y z qx qy qz qw\n");
  for (const StampedPose& p : trajectory) {
    Eigen::Quaterniond q(p.T_world_sensor.linear());
    if (q.w() < 0.0) q.coeffs() *= -1.0;
    const Eigen::Vector3d t = p.T_world_sensor.translation();
    w.line({p.timestamp_s, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
  }
  w.close();
}

std::vector<double> readKittiTimes(const std::string& path) {
  const std::vector<Line> lines = readDataLines(path, false);
  std::vector<double> times;
  for (const Line& l : lines) times.push_back(parseCount(l, path, times.size(), 1, "one time in seconds")[0]);
  return times;
}

Trajectory readKittiPoses(const std::string& path, const std::optional<std::vector<double>>& times) {
  const std::vector<Line> lines = readDataLines(path, false);
  if (times && times->size() != lines.size()) {
    throw InputError(path, InputError::kNoFrame,
                     std::to_string(lines.size()) + " poses but " + std::to_string(times->size()) +
                         " times were given (one time per pose)");
  }
  Trajectory out;
  out.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::vector<double> v = parseCount(lines[i], path, i, 12, "KITTI pose: 3x4 matrix, row-major");
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    for (Eigen::Index r = 0; r < 3; ++r) {
      for (Eigen::Index c = 0; c < 3; ++c) R(r, c) = v[static_cast<std::size_t>(4 * r + c)];
      t[r] = v[static_cast<std::size_t>(4 * r + 3)];
    }
    StampedPose p;
    p.timestamp_s = times ? (*times)[i] : static_cast<double>(i);
    p.T_world_sensor.linear() = checkedRotation(R, path, i, lines[i].index);
    p.T_world_sensor.translation() = t;
    out.push_back(p);
  }
  if (times) checkStrictlyIncreasing(out, path, lines);
  return out;
}

Trajectory readTumTrajectory(const std::string& path) {
  const std::vector<Line> lines = readDataLines(path, true);
  Trajectory out;
  out.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::vector<double> v = parseCount(lines[i], path, i, 8, "TUM: timestamp x y z qx qy qz qw");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kRotationTolerance)) {
      throw InputError(
          path, static_cast<std::int64_t>(i),
          lineRef(lines[i].index) + "quaternion norm " + fmt17(norm) + " is not 1 (tolerance 1e-3)");
    }
    if (norm != 1.0) q.normalize();
    StampedPose p;
    p.timestamp_s = v[0];
    p.T_world_sensor.linear() = q.toRotationMatrix();
    p.T_world_sensor.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  checkStrictlyIncreasing(out, path, lines);
  return out;
}

TrajectoryFormat detectTrajectoryFormat(const std::string& path) {
  const std::vector<Line> lines = readDataLines(path, true);
  const std::vector<double> v = parseValues(lines.front(), path, 0);
  if (v.size() == 12) return TrajectoryFormat::kKitti;
  if (v.size() == 8) return TrajectoryFormat::kTum;
  throw InputError(path, 0,
                   lineRef(lines.front().index) + std::to_string(v.size()) +
                       " values: neither KITTI (12 per line) nor TUM (8 per line); give --format");
}

Trajectory readTrajectory(const std::string& path, TrajectoryFormat format) {
  return format == TrajectoryFormat::kKitti ? readKittiPoses(path) : readTumTrajectory(path);
}

}  // namespace suma::io
