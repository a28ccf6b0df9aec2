#pragma once
// Shared by the process tests: a private network namespace with multicast on loopback (udpm://
// inside it reaches no other machine), starting and waiting for the processes under test, and
// reading a whole output file.
#include <filesystem>
#include <string>
#include <vector>

#include <sys/types.h>

namespace suma::test {

/// unshare(CLONE_NEWNET) for this process, then loopback up with a multicast route. False with the
/// reason in `why` (not root, or iproute2 missing); the caller skips, or fails when CI=true.
bool enterLoopbackNamespace(std::string& why);

/// Starts args[0] (a path) with `args` as its argv, stdout and stderr into `log`; the child's pid.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log);

/// Waits for `pid` at most `seconds`; kills it past that. Returns the exit status (-1: killed or
/// ended by a signal).
int waitExit(pid_t pid, double seconds);

/// The whole file (empty when it cannot be read).
std::string readWholeFile(const std::filesystem::path& path);

}  // namespace suma::test
