#include "suma/ipc/graph_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "suma/core/errors.hpp"
#include "suma/ipc/gnss_codec.hpp"

namespace suma::ipc {

namespace {

bool finite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool unitQuaternion(const double* q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::abs(n - 1.0) <= 1e-6;
}

bool validId(std::int64_t id) {
  return id >= 0 && id <= static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max());
}

// Big-endian int32 at `offset` (LCM's wire order), or -1 when the bytes end before it.
std::int64_t peekInt32(const void* data, std::size_t size, std::size_t offset) {
  if (offset + 4 > size) return -1;
  const auto* b = static_cast<const std::uint8_t*>(data) + offset;
  const std::uint32_t u = (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
                          (std::uint32_t{b[2]} << 8) | std::uint32_t{b[3]};
  return static_cast<std::int32_t>(u);
}

// The generated decoders resize their arrays to the lengths the message states before they read
// them: a message with the right type hash and a huge length would allocate gigabytes. These check
// the stated lengths against the bytes first (fixed-size types need nothing).
template <class T>
bool plausible(const void*, std::size_t) {
  return true;
}

template <>
bool plausible<corrected_poses_t>(const void* data, std::size_t size) {
  // hash(8) utime(8) graph_revision(8) edge_seq(8) num_poses(4) scan_id[n](8n) num_values(4) ...
  const std::int64_t n = peekInt32(data, size, 32);
  if (n < 0 || 36 + 8 * static_cast<std::size_t>(n) + 4 > size) return false;
  const std::int64_t v = peekInt32(data, size, 36 + 8 * static_cast<std::size_t>(n));
  return v >= 0 && 40 + 8 * static_cast<std::size_t>(n + v) <= size;
}

template <>
bool plausible<scan_t>(const void* data, std::size_t size) {
  // hash(8) utime(8) seq(8) sensor(4+n) frame(4+n) num_points(4) num_coords(4) xyz(4c) intensity(4p)
  // num_time_offsets(4) time_offset_s(4t): walk the lengths before the decoder allocates them.
  std::size_t at = 24;
  for (int k = 0; k < 2; ++k) {
    const std::int64_t n = peekInt32(data, size, at);
    if (n < 1 || at + 4 + static_cast<std::size_t>(n) > size) return false;
    at += 4 + static_cast<std::size_t>(n);
  }
  const std::int64_t p = peekInt32(data, size, at);
  const std::int64_t c = peekInt32(data, size, at + 4);
  if (p < 0 || c < 0) return false;
  at += 8 + 4 * static_cast<std::size_t>(c) + 4 * static_cast<std::size_t>(p);
  const std::int64_t t = peekInt32(data, size, at);
  return t >= 0 && at + 4 + 4 * static_cast<std::size_t>(t) == size;
}

/// Whether `count` consecutive strings from `at` have lengths the bytes can hold and of at least 1 (the
/// NUL): lcm-gen's decoders accept a negative length and compute `length - 1` (signed overflow for
/// INT_MIN, then a huge std::string::assign; found by tools/fuzz.sh).
bool stringsFit(const void* data, std::size_t size, std::size_t at, int count) {
  for (int k = 0; k < count; ++k) {
    const std::int64_t n = peekInt32(data, size, at);
    if (n < 1 || at + 4 + static_cast<std::size_t>(n) > size) return false;
    at += 4 + static_cast<std::size_t>(n);
  }
  return true;
}

template <>
bool plausible<pose_t>(const void* data, std::size_t size) {
  return stringsFit(data, size, 24, 2);  // hash(8) utime(8) scan_id(8) frame child_frame ...
}

template <>
bool plausible<gnss_t>(const void* data, std::size_t size) {
  return stringsFit(data, size, 16, 1);  // hash(8) utime(8) sensor ...
}

template <>
bool plausible<scan_end_t>(const void* data, std::size_t size) {
  return stringsFit(data, size, 16, 1);  // hash(8) utime(8) sensor last_seq num_scans
}

// pose_graph_edge_t: hash(8) utime seq from_id to_id (4 x 8) kind(1) translation(24) rotation(32)
// information(288) from_pose(56) from_time_s to_time_s (2 x 8), then num_fixes(4) and the fixes.
constexpr std::size_t kEdgeFixedBytes = 8 + 4 * 8 + 1 + 3 * 8 + 4 * 8 + 36 * 8 + 7 * 8 + 2 * 8;
// A nested gnss_t (encoded without its hash): utime(8) sensor(4+n) latitude longitude altitude
// (3 x 8) fix_quality(1) fix_mode num_satellites (2 x 2) hdop(8) position_covariance(72)
// covariance_type(1) roll pitch (2 x 8) has_sensor_from_gnss(1) sensor_from_gnss(96).
constexpr std::size_t kGnssAfterSensorBytes = 3 * 8 + 1 + 2 * 2 + 8 + 9 * 8 + 1 + 2 * 8 + 1 + 12 * 8;

template <>
bool plausible<pose_graph_edge_t>(const void* data, std::size_t size) {
  // lcm-gen's decoder resizes `fixes` to num_fixes before it reads them, and a nested string's
  // negative length is the same undefined behaviour as pose_t's: walk the bytes first.
  const std::int64_t n = peekInt32(data, size, kEdgeFixedBytes);
  std::size_t at = kEdgeFixedBytes + 4;
  // Each fix takes at least 8 + 4 + 1 + kGnssAfterSensorBytes bytes.
  if (n < 0 || at > size || static_cast<std::size_t>(n) > (size - at) / (13 + kGnssAfterSensorBytes))
    return false;
  for (std::int64_t k = 0; k < n; ++k) {
    at += 8;  // utime
    const std::int64_t len = peekInt32(data, size, at);
    if (len < 1 || at + 4 + static_cast<std::size_t>(len) > size) return false;
    at += 4 + static_cast<std::size_t>(len) + kGnssAfterSensorBytes;
    if (at > size) return false;
  }
  return at == size;
}

template <>
bool plausible<status_t>(const void* data, std::size_t size) {
  // hash(8) utime(8) process(4+n) pid(4) revision(8) lag_s(8) queue_depth(4) num_counters(4)
  // counter_names(c x (4+n)) counter_values(8c) last_error(4+n). A size check alone let a 64-byte
  // message state 2^31 counters: the decoder then made that many strings (found by tools/fuzz.sh).
  std::size_t at = 16;
  const auto skipString = [&] {
    const std::int64_t n = peekInt32(data, size, at);
    if (n < 1 || at + 4 + static_cast<std::size_t>(n) > size) return false;
    at += 4 + static_cast<std::size_t>(n);
    return true;
  };
  if (!skipString()) return false;
  at += 4 + 8 + 8 + 4;
  const std::int64_t c = peekInt32(data, size, at);
  at += 4;
  // Each counter takes at least 13 bytes (a 1-byte name with its length, and its value).
  if (c < 0 || at > size || static_cast<std::size_t>(c) > (size - at) / 13) return false;
  for (std::int64_t k = 0; k < c; ++k) {
    if (!skipString()) return false;
  }
  at += 8 * static_cast<std::size_t>(c);
  return skipString() && at == size;
}

template <>
bool plausible<map_points_t>(const void* data, std::size_t size) {
  // hash(8) utime(8) scan_id(8) total_points(4) num_values(4) xyz(4v) num_scan_values(4) scan_xyz(4s)
  const std::int64_t v = peekInt32(data, size, 28);
  if (v < 0 || 32 + 4 * static_cast<std::size_t>(v) + 4 > size) return false;
  const std::size_t at = 32 + 4 * static_cast<std::size_t>(v);
  const std::int64_t n = peekInt32(data, size, at);
  return n >= 0 && at + 4 + 4 * static_cast<std::size_t>(n) == size;
}

}  // namespace

void poseToArray(const Eigen::Isometry3d& T, double* out) {
  const Eigen::Quaterniond q(T.rotation());
  out[0] = T.translation().x();
  out[1] = T.translation().y();
  out[2] = T.translation().z();
  out[3] = q.w();
  out[4] = q.x();
  out[5] = q.y();
  out[6] = q.z();
}

Eigen::Isometry3d poseFromArray(const double* in) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(in[3], in[4], in[5], in[6]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(in[0], in[1], in[2]);
  return T;
}

pose_graph_edge_t toMessage(const WireEdge& w) {
  pose_graph_edge_t m;
  m.utime = w.utime;
  m.seq = w.seq;
  m.from_id = w.edge.from;
  m.to_id = w.edge.to;
  m.kind = w.edge.kind == PoseGraphEdge::Kind::Loop ? pose_graph_edge_t::LOOP : pose_graph_edge_t::ODOMETRY;
  double p[7];
  poseToArray(w.edge.T_from_to, p);
  std::memcpy(m.translation, p, sizeof(m.translation));
  std::memcpy(m.rotation, p + 3, sizeof(m.rotation));
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) m.information[6 * r + c] = w.edge.information(r, c);
  }
  poseToArray(w.T_world_from, m.from_pose);
  m.from_time_s = w.from_time_s;
  m.to_time_s = w.to_time_s;
  if (w.fixes_only) {
    m.kind = pose_graph_edge_t::FIXES;
    m.from_id = m.to_id = 0;
  }
  m.num_fixes = static_cast<std::int32_t>(w.fixes.size());
  m.fixes.reserve(w.fixes.size());
  for (const GnssFix& f : w.fixes) m.fixes.push_back(toMessage(f, "gnss", w.T_sensor_gnss));
  return m;
}

WireEdge fromMessage(const pose_graph_edge_t& m, const std::string& channel) {
  const auto bad = [&](const std::string& what) {
    return InputError(channel, m.seq, "pose_graph_edge_t " + what);
  };
  if (m.seq < 0) throw bad("has a negative seq");
  if (!validId(m.from_id) || !validId(m.to_id)) {
    throw bad("ids " + std::to_string(m.from_id) + " -> " + std::to_string(m.to_id) + " are not scan ids");
  }
  if (m.kind != pose_graph_edge_t::ODOMETRY && m.kind != pose_graph_edge_t::LOOP &&
      m.kind != pose_graph_edge_t::FIXES) {
    throw bad("has unknown kind " + std::to_string(m.kind));
  }
  if (!finite(m.translation, 3) || !finite(m.rotation, 4) || !finite(m.information, 36) ||
      !finite(m.from_pose, 7) || !std::isfinite(m.from_time_s) || !std::isfinite(m.to_time_s)) {
    throw bad("has non-finite values");
  }
  if (m.num_fixes < 0 || static_cast<std::size_t>(m.num_fixes) != m.fixes.size()) {
    throw bad("num_fixes " + std::to_string(m.num_fixes) + " disagrees with its " +
              std::to_string(m.fixes.size()) + " fixes");
  }
  if (!unitQuaternion(m.rotation) || !unitQuaternion(m.from_pose + 3)) throw bad("has a non-unit quaternion");
  WireEdge w;
  w.seq = m.seq;
  w.utime = m.utime;
  w.edge.from = static_cast<std::uint32_t>(m.from_id);
  w.edge.to = static_cast<std::uint32_t>(m.to_id);
  w.edge.kind = m.kind == pose_graph_edge_t::LOOP ? PoseGraphEdge::Kind::Loop : PoseGraphEdge::Kind::Odometry;
  double p[7];
  std::memcpy(p, m.translation, sizeof(m.translation));
  std::memcpy(p + 3, m.rotation, sizeof(m.rotation));
  w.edge.T_from_to = poseFromArray(p);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) w.edge.information(r, c) = m.information[6 * r + c];
  }
  w.T_world_from = poseFromArray(m.from_pose);
  w.from_time_s = m.from_time_s;
  w.to_time_s = m.to_time_s;
  w.fixes_only = m.kind == pose_graph_edge_t::FIXES;
  w.fixes.reserve(m.fixes.size());
  for (std::size_t k = 0; k < m.fixes.size(); ++k) {
    try {
      w.fixes.push_back(fromMessage(m.fixes[k], channel));
    } catch (const InputError& e) {
      throw bad("fix " + std::to_string(k) + ": " + e.what());
    }
    if (!w.T_sensor_gnss) w.T_sensor_gnss = sensorFromGnss(m.fixes[k]);
  }
  return w;
}

corrected_poses_t toMessage(const Corrections& c) {
  corrected_poses_t m;
  m.utime = c.utime;
  m.graph_revision = c.revision;
  m.edge_seq = c.edge_seq;
  m.num_poses = static_cast<std::int32_t>(c.poses.size());
  m.num_values = 7 * m.num_poses;
  m.scan_id.resize(c.poses.size());
  m.poses.resize(7 * c.poses.size());
  for (std::size_t i = 0; i < c.poses.size(); ++i) {
    m.scan_id[i] = c.poses[i].first;
    poseToArray(c.poses[i].second, &m.poses[7 * i]);
  }
  return m;
}

Corrections fromMessage(const corrected_poses_t& m, const std::string& channel) {
  const auto bad = [&](const std::string& what) {
    return InputError(channel, m.graph_revision, "corrected_poses_t " + what);
  };
  if (m.num_poses < 0 || m.num_values != 7 * m.num_poses || m.scan_id.size() != std::size_t(m.num_poses) ||
      m.poses.size() != std::size_t(m.num_values)) {
    throw bad("array sizes disagree (num_poses " + std::to_string(m.num_poses) + ", num_values " +
              std::to_string(m.num_values) + ")");
  }
  if (!finite(m.poses.data(), m.poses.size())) throw bad("has non-finite values");
  Corrections c;
  c.revision = m.graph_revision;
  c.edge_seq = m.edge_seq;
  c.utime = m.utime;
  c.poses.reserve(m.scan_id.size());
  for (std::size_t i = 0; i < m.scan_id.size(); ++i) {
    if (!validId(m.scan_id[i])) throw bad("has scan id " + std::to_string(m.scan_id[i]));
    if (!unitQuaternion(&m.poses[7 * i + 3])) throw bad("has a non-unit quaternion");
    c.poses.emplace_back(static_cast<std::uint32_t>(m.scan_id[i]), poseFromArray(&m.poses[7 * i]));
  }
  return c;
}

template <class T>
std::optional<T> decode(const void* data, std::size_t size) {
  if (data == nullptr || size > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    return std::nullopt;
  if (!plausible<T>(data, size)) return std::nullopt;
  T msg;
  try {
    if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) return std::nullopt;
  } catch (const std::exception&) {  // a length the allocator refuses
    return std::nullopt;
  }
  return msg;
}

map_points_t mapPointsMessage(const Scan& scan, const Eigen::Isometry3d& T, std::int64_t scan_id,
                              std::int64_t utime, std::size_t max_points) {
  map_points_t m{};
  m.utime = utime;
  m.scan_id = scan_id;
  const std::vector<Point>& pts = scan.points;
  m.total_points = static_cast<std::int32_t>(pts.size());
  const std::size_t n = pts.size();
  const std::size_t stride =
      max_points == 0 ? n + 1 : std::max<std::size_t>(1, (n + max_points - 1) / max_points);
  m.xyz.reserve(3 * (n / stride + 1));
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < n && max_points > 0; i += stride) {
    const Eigen::Vector3f w = R * Eigen::Vector3f(pts[i].x, pts[i].y, pts[i].z) + t;
    m.xyz.insert(m.xyz.end(), {w.x(), w.y(), w.z()});
  }
  m.num_values = static_cast<std::int32_t>(m.xyz.size());
  return m;
}

map_points_t mapPointsMessage(const std::vector<Eigen::Vector3f>& world, std::int64_t scan_id,
                              std::int64_t utime, std::size_t max_points, const Scan* scan,
                              const Eigen::Isometry3d& T_world_sensor, std::size_t max_scan_points) {
  map_points_t m{};
  if (scan != nullptr) {  // the current scan, decimated, at its pose
    const map_points_t s = mapPointsMessage(*scan, T_world_sensor, scan_id, utime, max_scan_points);
    m.scan_xyz = s.xyz;
    m.num_scan_values = s.num_values;
  }
  m.utime = utime;
  m.scan_id = scan_id;
  const std::size_t n = world.size();
  m.total_points =
      static_cast<std::int32_t>(std::min<std::size_t>(n, std::numeric_limits<std::int32_t>::max()));
  const std::size_t stride =
      max_points == 0 ? n + 1 : std::max<std::size_t>(1, (n + max_points - 1) / max_points);
  m.xyz.reserve(3 * (n / stride + 1));
  for (std::size_t i = 0; i < n && max_points > 0; i += stride)
    m.xyz.insert(m.xyz.end(), {world[i].x(), world[i].y(), world[i].z()});
  m.num_values = static_cast<std::int32_t>(m.xyz.size());
  return m;
}

template std::optional<pose_graph_edge_t> decode<pose_graph_edge_t>(const void*, std::size_t);
template std::optional<edge_ack_t> decode<edge_ack_t>(const void*, std::size_t);
template std::optional<corrected_poses_t> decode<corrected_poses_t>(const void*, std::size_t);
template std::optional<status_t> decode<status_t>(const void*, std::size_t);
template std::optional<pose_t> decode<pose_t>(const void*, std::size_t);
template std::optional<gnss_t> decode<gnss_t>(const void*, std::size_t);
template std::optional<scan_t> decode<scan_t>(const void*, std::size_t);
template std::optional<scan_ack_t> decode<scan_ack_t>(const void*, std::size_t);
template std::optional<scan_end_t> decode<scan_end_t>(const void*, std::size_t);
template std::optional<map_points_t> decode<map_points_t>(const void*, std::size_t);

}  // namespace suma::ipc
