#pragma once
// GnssFix <-> gnss_t: what the driver shim publishes on SUMA_GNSS and what the odometry process (and
// an LCM log read as a source) turns back into fixes for georeferencing (docs/georeferencing.md).
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "suma/core/gnss.hpp"
#include "suma/gnss_t.hpp"

namespace suma::ipc {

/// GnssFix -> gnss_t (utime rounded to microseconds). The accuracies become a diagonal ENU
/// covariance (COVARIANCE_DIAGONAL_KNOWN with both, APPROXIMATED with one, UNKNOWN with none);
/// `T_sensor_gnss`, where the source knows it, travels with every fix.
suma::gnss_t toMessage(const GnssFix& fix, const std::string& sensor,
                       const std::optional<Eigen::Isometry3d>& T_sensor_gnss = std::nullopt);

/// gnss_t -> GnssFix; throws InputError("<channel>", -1, ...) for a message no source could have
/// sent: a latitude or longitude out of range or not finite, a fix quality off the GGA scale, a
/// negative or non-finite variance, a non-rigid T_sensor_gnss. (Whether a valid fix is usable,
/// e.g. quality 0, is the georeferencing's screening, with its reasons.)
GnssFix fromMessage(const suma::gnss_t& msg, const std::string& channel = "SUMA_GNSS");

/// The message's T_sensor_gnss, nullopt where it carries none (checked by fromMessage).
std::optional<Eigen::Isometry3d> sensorFromGnss(const suma::gnss_t& msg);

}  // namespace suma::ipc
