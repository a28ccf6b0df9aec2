#include "netns.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>

#include <sched.h>

namespace suma::test {

bool enterLoopbackNamespace(std::string& why) {
  if (::unshare(CLONE_NEWNET) != 0) {
    why = "a private network namespace is not permitted here (unshare -n needs root or CAP_SYS_ADMIN)";
    return false;
  }
  if (std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") !=
      0) {
    why = "cannot set up loopback multicast in the namespace (is iproute2 installed?)";
    return false;
  }
  return true;
}

std::string readWholeFile(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace suma::test
