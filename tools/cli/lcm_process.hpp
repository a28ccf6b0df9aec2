#pragma once
// What the deployment's processes (suma driver, suma odometry) share: opening the LCM URL with a
// message that says how to fix a missing multicast route, and SIGINT / SIGTERM as a flag (stop_signal.hpp).
#include <csignal>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "stop_signal.hpp"

namespace suma::cli {

/// Opens `url` ("" = LCM's default); throws suma::Error with the fix when it is not usable. With
/// `warn`, prints deploy::checkLcmUrl's warnings (e.g. no recv_buf_size for 2 MB scans) on stderr
/// as "<who>: warning: ...".
std::unique_ptr<lcm::LCM> openLcm(const std::string& url, const std::string& who = "", bool warn = false);

}  // namespace suma::cli
