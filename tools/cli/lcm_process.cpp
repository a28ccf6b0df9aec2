#include "lcm_process.hpp"

#include <iostream>

#include "suma/core/errors.hpp"
#include "suma/deploy/lcm_preflight.hpp"

namespace suma::cli {

std::unique_ptr<lcm::LCM> openLcm(const std::string& url, const std::string& who, bool warn) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good()) {
    throw Error("cannot open LCM '" + (url.empty() ? std::string("default") : url) +
                "': for udpm, check the multicast route (ip route add 224.0.0.0/4 dev lo) and that "
                "lo has multicast on (ip link set lo multicast on); for 2 MB scans add "
                "recv_buf_size=4194304 to the URL and raise net.core.rmem_max (docs/deployment.md)");
  }
  if (warn) {
    for (const auto& f : deploy::checkLcmUrl(url)) {
      if (f.level == deploy::LcmFinding::Level::Warning)
        std::cerr << who << ": warning: " << f.message << "\n";
    }
  }
  return lcm;
}

}  // namespace suma::cli
