// suma graph: the pose-graph optimiser as a process of the live deployment (deploy::GraphNode).
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <lcm/lcm-cpp.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "georef_export.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/graph_node.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/geo/georef.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma graph --journal FILE [options]

The pose-graph optimiser of a live deployment (docs/deployment.md). Subscribes the odometry's
edges (SUMA_GRAPH_EDGE), writes each to the journal FILE and makes it durable before it
acknowledges it (SUMA_GRAPH_ACK), optimises with CHOLMOD on its own thread (an optimisation per
loop edge, as `suma run` does in process) and publishes the corrected poses (SUMA_GRAPH_POSES)
with a revision that increases strictly, across restarts too. A status (SUMA_STATUS) every second.

GNSS fixes (from `suma odometry` with --gnss-factors online, its default with loops on) travel
inside the edge stream and are journaled with it: from the first fix on the graph holds online GNSS
position factors as `suma run` does in process (the map-to-ENU frame estimated every 10 odometry
edges, the gated fixes as position priors; docs/georeferencing.md). Without fixes it optimises as
before. The status counts them: gnss_fixes, gnss_updates, gnss_priors, gnss_gated_out,
gnss_downweighted, gnss_first_scan, gnss_drift_scan, gnss_odometry_sigma_um.

Restarted after a crash (kill -9 included), it rebuilds its graph from FILE (a torn last record
is dropped and counted), announces the last edge it holds, and the odometry resends the rest. A
new odometry run needs a new (or deleted) journal.

  --journal FILE   the edge journal (created when missing)
  --lcm URL        LCM provider (default: LCM's, udpm://239.255.76.67:7667?ttl=0, or $LCM_DEFAULT_URL);
                   udpm needs a multicast route, e.g. `ip route add 224.0.0.0/4 dev lo` on one host
  --edge-sigma M   standard deviation of an edge's best-determined direction (default 0.02 m,
                   as `suma run`)
  --gnss-odometry-sigma M  online GNSS factors: priors from the first frame estimate on, the odometry
                   trusted at this random-walk sigma per scan (default: no priors until the fixes
                   show drift, then the edges' 0.02 m; as suma run)
  --geo-origin LAT,LON,ALT  online GNSS factors: the ENU frame's origin (WGS84, ellipsoidal
                   height), as given to suma odometry / suma run (default: the first usable fix)
  --status-period S  seconds between two status_t and repeated acknowledgements (default 1)
  --quiet          no start and stop lines on stderr

SIGINT / SIGTERM: runs a last optimisation, publishes it and exits 0.
)";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void onSignal(int) { g_stop = 1; }

}  // namespace

int cmdGraph(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"--journal", "--lcm", "--edge-sigma", "--gnss-odometry-sigma", "--geo-origin", "--status-period"},
      {"--help", "--quiet"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const auto journal = args.value("--journal");
  if (!journal) throw UsageError("--journal FILE is required (see suma graph --help)");
  deploy::GraphNodeOptions options;
  options.journal_path = *journal;
  if (const auto dir = std::filesystem::path(*journal).parent_path(); !dir.empty()) {
    std::filesystem::create_directories(dir);  // a deployment's fresh output directory
  }
  options.optimiser.edge_sigma_m = args.doubleValue("--edge-sigma", options.optimiser.edge_sigma_m);
  if (!(options.optimiser.edge_sigma_m > 0.0)) throw UsageError("--edge-sigma must be positive");
  options.optimiser.gnss_odometry_sigma_m = gnssOdometrySigma(args);
  if (const auto v = args.doubleList("--geo-origin", 3))
    options.optimiser.gnss_options.georef.origin = geo::checkedOrigin((*v)[0], (*v)[1], (*v)[2]);
  options.status_period_s = args.doubleValue("--status-period", options.status_period_s);
  if (!(options.status_period_s > 0.0)) throw UsageError("--status-period must be positive");
  const bool quiet = args.flag("--quiet");
  deploy::useFixedMallocThresholds();  // a long-running process: freed big blocks go back (decision 100)

  const std::string url = args.value("--lcm", "");
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    throw Error("cannot open LCM '" + (url.empty() ? std::string("default") : url) +
                "': for udpm, check the multicast route (ip route add 224.0.0.0/4 dev lo) and that "
                "lo has multicast on (ip link set lo multicast on)");
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  deploy::GraphNode node(lcm, options);
  if (!quiet) {
    const auto s = node.stats();
    std::cerr << "suma graph: journal " << *journal << ": " << s.edges_replayed << " edges replayed"
              << (s.journal_torn_records ? ", a torn last record dropped" : "") << ", revision "
              << node.revision() << "; listening\n";
  }
  while (!g_stop) {
    lcm.handleTimeout(100);  // -1 on EINTR (a signal): the loop condition decides
    node.poll();
  }
  node.finish();
  if (!quiet) {
    const auto s = node.stats();
    std::cerr << "suma graph: stopped: " << (node.ackedSeq() + 1) << " edges held, " << s.edges_journaled
              << " journaled in this run, revision " << node.revision() << ", " << s.decode_errors
              << " undecodable messages";
    const pipeline::OnlineGnssStats g = node.gnssStats();
    if (g.fixes > 0) {
      std::cerr << "; online GNSS factors: " << g.priors << " of " << g.fixes << " fixes as position priors, "
                << g.updates << " updates, " << g.gated_out << " gated out, " << g.downweighted
                << " down-weighted";
      if (g.priors > 0) std::cerr << ", odometry trusted at " << g.odometry_sigma_m << " m";
      if (g.priors == 0 && g.updates > 0)
        std::cerr << " (no drift found: the rigid transform explains the fixes)";
    }
    std::cerr << "\n";
  }
  return 0;
}

}  // namespace suma::cli
