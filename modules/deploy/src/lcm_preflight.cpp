#include "suma/deploy/lcm_preflight.hpp"

#include <cstdlib>
#include <fstream>
#include <map>

#include <lcm/lcm-cpp.hpp>

namespace suma::deploy {

namespace {

constexpr long long kScanBuffer = 4194304;  // 2 MB scans: docs/platform-notes

std::map<std::string, std::string> query(const std::string& url) {
  std::map<std::string, std::string> q;
  const auto at = url.find('?');
  if (at == std::string::npos) return q;
  std::size_t i = at + 1;
  while (i < url.size()) {
    const auto amp = url.find('&', i);
    const std::string kv = url.substr(i, amp == std::string::npos ? std::string::npos : amp - i);
    const auto eq = kv.find('=');
    q[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (amp == std::string::npos) break;
    i = amp + 1;
  }
  return q;
}

}  // namespace

std::vector<LcmFinding> checkLcmUrl(const std::string& given) {
  using L = LcmFinding::Level;
  std::vector<LcmFinding> out;
  std::string url = given;
  if (url.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    url = env != nullptr && *env != '\0' ? env : "udpm://239.255.76.67:7667?ttl=0";
  }
  const auto scheme_end = url.find("://");
  const std::string scheme = scheme_end == std::string::npos ? "" : url.substr(0, scheme_end);
  if (scheme != "udpm") {
    if (scheme != "memq" && scheme != "file" && scheme != "tcpq") {
      out.push_back(
          {L::Error, "'" + url + "': not an LCM URL this deployment knows (udpm://GROUP:PORT?...)"});
    } else if (scheme != "udpm") {
      out.push_back({L::Info, "'" + url + "': " + scheme + " provider, no network set-up needed"});
    }
    return out;
  }
  const std::string host =
      url.substr(scheme_end + 3, url.find_first_of(":?", scheme_end + 3) - scheme_end - 3);
  const auto q = query(url);
  {
    lcm::LCM probe(url);
    if (!probe.good()) {
      out.push_back(
          {L::Error, "LCM cannot open '" + url + "': is there a multicast route for " + host +
                         "? On one host: ip link set lo multicast on && ip route add 224.0.0.0/4 dev "
                         "lo (on a LAN: a route on the vehicle network's interface)"});
    }
  }
  const auto ttl = q.find("ttl");
  if (ttl == q.end() || ttl->second == "0") {
    out.push_back({L::Info, "ttl=0: the traffic stays on this host (ttl=1 puts it on the LAN)"});
  } else {
    out.push_back({L::Info, "ttl=" + ttl->second + ": the traffic leaves this host (ttl=0 keeps it here)"});
  }
  long long rmem = -1;
  std::ifstream("/proc/sys/net/core/rmem_max") >> rmem;
  const auto buf = q.find("recv_buf_size");
  if (buf == q.end()) {
    out.push_back({L::Warning, "no recv_buf_size in '" + url +
                                   "': 2 MB scans are dropped with the default socket "
                                   "buffer; add &recv_buf_size=" +
                                   std::to_string(kScanBuffer) +
                                   " (and sysctl -w net.core.rmem_max=" + std::to_string(kScanBuffer) + ")"});
  } else {
    const long long want = std::atoll(buf->second.c_str());
    if (rmem >= 0 && want > rmem) {
      out.push_back({L::Warning, "recv_buf_size=" + buf->second + " is above net.core.rmem_max (" +
                                     std::to_string(rmem) +
                                     "): the kernel caps it; sysctl -w net.core.rmem_max=" + buf->second});
    }
  }
  return out;
}

}  // namespace suma::deploy
