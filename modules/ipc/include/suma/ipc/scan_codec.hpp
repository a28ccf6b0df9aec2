#pragma once
#include <cstdint>
#include <string>

#include "suma/core/scan.hpp"
#include "suma/scan_t.hpp"

namespace suma::ipc {

/// Default channel names of the deployment.
inline constexpr const char* kScanChannel = "SUMA_SCAN";
inline constexpr const char* kScanAckChannel = "SUMA_SCAN_ACK";  ///< scan_ack_t, odometry -> driver
inline constexpr const char* kScanEndChannel = "SUMA_SCAN_END";  ///< scan_end_t, driver -> odometry

/// Scan -> scan_t (utime from timestamp_s, rounded to microseconds; the per-point times where the
/// scan has them).
suma::scan_t toMessage(const Scan& scan, std::int64_t seq, const std::string& sensor,
                       const std::string& frame = "velodyne");

/// scan_t -> Scan; throws InputError("<channel>", seq, ...) if the array sizes are inconsistent or
/// a coordinate is not finite.
Scan fromMessage(const suma::scan_t& msg, const std::string& channel = kScanChannel);

/// "1.3.1": the LCM library this build links (from pkg-config at configure time).
std::string lcmVersion();

}  // namespace suma::ipc
