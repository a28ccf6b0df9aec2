#include "suma/ipc/scan_codec.hpp"

#include <cmath>

#include "suma/core/errors.hpp"

namespace suma::ipc {

suma::scan_t toMessage(const Scan& scan, std::int64_t seq, const std::string& sensor,
                       const std::string& frame) {
  suma::scan_t m;
  m.utime = static_cast<std::int64_t>(std::llround(scan.timestamp_s * 1e6));
  m.seq = seq;
  m.sensor = sensor;
  m.frame = frame;
  const std::size_t n = scan.points.size();
  m.num_points = static_cast<std::int32_t>(n);
  m.num_coords = static_cast<std::int32_t>(3 * n);
  m.xyz.resize(3 * n);
  m.intensity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.xyz[3 * i + 0] = scan.points[i].x;
    m.xyz[3 * i + 1] = scan.points[i].y;
    m.xyz[3 * i + 2] = scan.points[i].z;
    m.intensity[i] = scan.points[i].intensity;
  }
  m.num_time_offsets = scan.time_offset_s.size() == n ? static_cast<std::int32_t>(n) : 0;
  m.time_offset_s.assign(scan.time_offset_s.begin(), scan.time_offset_s.begin() + m.num_time_offsets);
  return m;
}

Scan fromMessage(const suma::scan_t& m, const std::string& channel) {
  if (m.num_points < 0 || m.num_coords != 3 * m.num_points ||
      m.xyz.size() != static_cast<std::size_t>(m.num_coords) ||
      m.intensity.size() != static_cast<std::size_t>(m.num_points) ||
      (m.num_time_offsets != 0 && m.num_time_offsets != m.num_points) ||
      m.time_offset_s.size() != static_cast<std::size_t>(m.num_time_offsets)) {
    throw InputError(channel, m.seq,
                     "scan_t array sizes disagree (num_points " + std::to_string(m.num_points) +
                         ", num_coords " + std::to_string(m.num_coords) + ", num_time_offsets " +
                         std::to_string(m.num_time_offsets) + ")");
  }
  for (std::size_t i = 0; i < m.xyz.size(); ++i) {
    if (!std::isfinite(m.xyz[i])) {
      throw InputError(channel, m.seq, "scan_t point " + std::to_string(i / 3) + " is not finite");
    }
  }
  Scan s;
  s.timestamp_s = static_cast<double>(m.utime) * 1e-6;
  s.points.resize(static_cast<std::size_t>(m.num_points));
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    s.points[i] = {m.xyz[3 * i], m.xyz[3 * i + 1], m.xyz[3 * i + 2], m.intensity[i]};
  }
  s.time_offset_s.assign(m.time_offset_s.begin(), m.time_offset_s.end());
  return s;
}

std::string lcmVersion() { return SUMA_LCM_VERSION; }

}  // namespace suma::ipc
