#include "suma/ipc/gnss_codec.hpp"

#include <algorithm>
#include <cmath>

#include "suma/core/errors.hpp"

namespace suma::ipc {

suma::gnss_t toMessage(const GnssFix& f, const std::string& sensor,
                       const std::optional<Eigen::Isometry3d>& T_sensor_gnss) {
  suma::gnss_t m;
  m.utime = static_cast<std::int64_t>(std::llround(f.timestamp_s * 1e6));
  m.sensor = sensor;
  m.latitude_deg = f.latitude_deg;
  m.longitude_deg = f.longitude_deg;
  m.altitude_m = f.altitude_m;
  m.fix_quality = static_cast<std::int8_t>(f.quality);
  m.fix_mode = static_cast<std::int16_t>(f.fix_mode);
  m.num_satellites = static_cast<std::int16_t>(f.num_satellites);
  m.hdop = f.hdop;
  const bool h = std::isfinite(f.horizontal_accuracy_m), v = std::isfinite(f.vertical_accuracy_m);
  for (double& c : m.position_covariance) c = (h || v) ? 0.0 : NAN;
  if (h || v) {
    m.position_covariance[0] = m.position_covariance[4] =
        h ? f.horizontal_accuracy_m * f.horizontal_accuracy_m : NAN;
    m.position_covariance[8] = v ? f.vertical_accuracy_m * f.vertical_accuracy_m : NAN;
  }
  m.covariance_type = (h && v)   ? suma::gnss_t::COVARIANCE_DIAGONAL_KNOWN
                      : (h || v) ? suma::gnss_t::COVARIANCE_APPROXIMATED
                                 : suma::gnss_t::COVARIANCE_UNKNOWN;
  m.roll_rad = f.roll_rad;
  m.pitch_rad = f.pitch_rad;
  m.has_sensor_from_gnss = T_sensor_gnss ? 1 : 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c)
      m.sensor_from_gnss[4 * r + c] = T_sensor_gnss ? T_sensor_gnss->matrix()(r, c) : NAN;
  }
  return m;
}

namespace {

[[noreturn]] void bad(const std::string& channel, const std::string& what) {
  throw InputError(channel, InputError::kNoFrame, "gnss_t: " + what);
}

// Accuracy (1-sigma) from a variance: NaN stays unknown; a negative or infinite one is no variance.
double sigma(double variance, const std::string& channel, const char* axis) {
  if (std::isnan(variance)) return NAN;
  if (!std::isfinite(variance) || variance < 0.0)
    bad(channel, std::string("the ") + axis + " variance is not >= 0");
  return std::sqrt(variance);
}

}  // namespace

GnssFix fromMessage(const suma::gnss_t& m, const std::string& channel) {
  if (!std::isfinite(m.latitude_deg) || std::abs(m.latitude_deg) > 90.0 || !std::isfinite(m.longitude_deg) ||
      std::abs(m.longitude_deg) > 180.0) {
    bad(channel, "latitude / longitude out of range");
  }
  if (m.fix_quality < suma::gnss_t::FIX_UNKNOWN || m.fix_quality > suma::gnss_t::FIX_SIMULATION) {
    bad(channel, "fix quality " + std::to_string(m.fix_quality) + " is not on the GGA scale");
  }
  GnssFix f;
  f.timestamp_s = static_cast<double>(m.utime) * 1e-6;
  f.latitude_deg = m.latitude_deg;
  f.longitude_deg = m.longitude_deg;
  f.altitude_m = m.altitude_m;
  // -1 (unknown) .. 8, checked above; a signed byte on the wire.
  f.quality = m.fix_quality < 0 ? gnss_quality::kUnknown : static_cast<unsigned char>(m.fix_quality);
  f.fix_mode = m.fix_mode;
  f.num_satellites = m.num_satellites;
  f.hdop = m.hdop;
  if (m.covariance_type != suma::gnss_t::COVARIANCE_UNKNOWN) {
    // The horizontal accuracy of the geo screening is one sigma per axis: the larger of east / north.
    const double e = sigma(m.position_covariance[0], channel, "east"),
                 n = sigma(m.position_covariance[4], channel, "north");
    f.horizontal_accuracy_m = std::isnan(e) ? n : (std::isnan(n) ? e : std::max(e, n));
    f.vertical_accuracy_m = sigma(m.position_covariance[8], channel, "up");
  }
  f.roll_rad = m.roll_rad;
  f.pitch_rad = m.pitch_rad;
  if (m.has_sensor_from_gnss != 0) {
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = m.sensor_from_gnss[4 * r + c];
    }
    const bool finite = R.allFinite() && std::isfinite(m.sensor_from_gnss[3]) &&
                        std::isfinite(m.sensor_from_gnss[7]) && std::isfinite(m.sensor_from_gnss[11]);
    if (!finite || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0)
      bad(channel, "sensor_from_gnss is not a rigid transform");
  }
  return f;
}

std::optional<Eigen::Isometry3d> sensorFromGnss(const suma::gnss_t& m) {
  if (m.has_sensor_from_gnss == 0) return std::nullopt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m.sensor_from_gnss[4 * r + c];
  }
  return T;
}

}  // namespace suma::ipc
