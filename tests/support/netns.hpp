#pragma once
// Shared by the process tests: a private network namespace with multicast on loopback (udpm://
// inside it reaches no other machine), and reading a whole output file.
#include <filesystem>
#include <string>

namespace suma::test {

/// unshare(CLONE_NEWNET) for this process, then loopback up with a multicast route. False with the
/// reason in `why` (not root, or iproute2 missing); the caller skips, or fails when CI=true.
bool enterLoopbackNamespace(std::string& why);

/// The whole file (empty when it cannot be read).
std::string readWholeFile(const std::filesystem::path& path);

}  // namespace suma::test
