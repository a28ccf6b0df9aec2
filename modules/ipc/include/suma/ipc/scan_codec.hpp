#pragma once
#include <cstdint>
#include <string>

#include "suma/core/scan.hpp"
#include "suma/scan_t.hpp"

namespace suma::ipc {

/// Default channel names of the deployment.
inline constexpr const char* kScanChannel = "SUMA_SCAN";

/// Scan -> scan_t (utime from timestamp_s, rounded to microseconds).
suma::scan_t toMessage(const Scan& scan, std::int64_t seq, const std::string& sensor,
                       const std::string& frame = "velodyne");

/// scan_t -> Scan; throws InputError("<channel>", seq, ...) if the array sizes are inconsistent.
Scan fromMessage(const suma::scan_t& msg, const std::string& channel = kScanChannel);

/// "1.3.1": the LCM library this build links (from pkg-config at configure time).
std::string lcmVersion();

}  // namespace suma::ipc
