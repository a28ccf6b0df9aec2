#pragma once
// What LCM on Linux needs before a deployment starts (docs/deployment.md, "LCM on Linux"), checked
// for one URL, each finding with the command that fixes it: udpm needs a multicast route for its
// group (LCM cannot join it otherwise), 2 MB scans need recv_buf_size in the URL and a kernel
// net.core.rmem_max at least as large, and the TTL decides whether traffic leaves the host.
#include <string>
#include <vector>

namespace suma::deploy {

struct LcmFinding {
  enum class Level { Info, Warning, Error };
  Level level = Level::Info;
  std::string message;  ///< what is wrong and the command that fixes it
};

/// Checks `url` ("" = LCM's default, or $LCM_DEFAULT_URL): parses it, opens it once (an error when
/// LCM refuses it), compares recv_buf_size with /proc/sys/net/core/rmem_max. Never throws.
std::vector<LcmFinding> checkLcmUrl(const std::string& url);

}  // namespace suma::deploy
