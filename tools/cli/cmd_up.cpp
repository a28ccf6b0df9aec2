// suma up: starts a whole deployment on one host from a YAML file (deploy::Supervisor).
#include <climits>
#include <iostream>

#include <unistd.h>

#include "args.hpp"
#include "commands.hpp"
#include "lcm_process.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/lcm_preflight.hpp"
#include "suma/deploy/supervisor.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma up DEPLOY.yaml [--check]

Starts the processes of a deployment (docs/deployment.md) in the file's order, prefixes each line
they print with [name], restarts a crashed one (non-zero exit or a signal) with a back-off that
doubles (restart: max_restarts, backoff_initial_s, backoff_max_s), and stops them in reverse order
(SIGTERM, SIGKILL after stop_timeout_s) on Ctrl-C / SIGTERM or when every process that is not a
daemon has ended. Example: docs/deploy.example.yaml.

  lcm: URL                  given to each process as --lcm URL
  processes:                a list of {name, args: [subcommand, options...], restart, daemon}

Before it starts anything it checks what LCM on Linux needs for the URL (a multicast route for the
group, recv_buf_size against net.core.rmem_max, the TTL) and prints each finding with its fix; an
error (LCM cannot open the URL) stops it. --check: only these checks.

Exit status: 0 when every process that is not a daemon exited 0, 1 otherwise.
)";

std::string selfExe() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw Error("up: cannot find the suma binary (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

}  // namespace

int cmdUp(const std::vector<std::string>& argv) {
  const Args args(argv, {}, {"--help", "--check"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("expected one DEPLOY.yaml (see suma up --help)");
  const deploy::DeploymentSpec spec = deploy::loadDeployment(args.positionals()[0]);
  bool refused = false;
  for (const auto& f : deploy::checkLcmUrl(spec.lcm_url)) {
    const bool error = f.level == deploy::LcmFinding::Level::Error;
    refused = refused || error;
    std::cout << "[up] "
              << (error                                           ? "error: "
                  : f.level == deploy::LcmFinding::Level::Warning ? "warning: "
                                                                  : "")
              << f.message << "\n";
  }
  if (refused) throw Error("up: LCM is not ready for '" + spec.lcm_url + "' (see above)");
  if (args.flag("--check")) return 0;
  installStopHandlers(false);  // every signal: the ordered stop of the children, never an abrupt exit
  deploy::Supervisor sup(spec, selfExe(), [](const std::string& line) { std::cout << line << std::endl; });
  const int rc = sup.run([] { return stopRequested(); });
  for (const auto& s : sup.states()) {
    std::cout << "[up] " << s.name << ": " << s.starts << " starts, " << s.restarts
              << " restarts, last status " << s.last_status << (s.gave_up ? ", gave up" : "") << "\n";
  }
  return rc;
}

}  // namespace suma::cli
