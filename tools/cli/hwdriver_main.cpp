// suma-hwdriver: `suma driver` with live sources, through MRPT's own drivers (modules/hwdrivers).
// A binary of its own so that `suma` does not link libmrpt-hwdrivers (~330 shared libraries, 0.4 s
// at every start; docs/decisions.md 77): `suma driver --velodyne-... / --nmea-...` executes it.
#include <algorithm>
#include <atomic>
#include <iostream>
#include <memory>
#include <thread>

#include "args.hpp"
#include "lcm_process.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/driver_node.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/hwdrivers/nmea_source.hpp"
#include "suma/hwdrivers/velodyne_source.hpp"

namespace {

using suma::cli::Args;
using suma::cli::UsageError;

int run(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"--lcm", "--rate", "--window", "--resend-timeout", "--end-timeout", "--velodyne-udp",
       "--velodyne-position-port", "--velodyne-pcap", "--velodyne-model", "--velodyne-calibration",
       "--velodyne-ip", "--nmea-file", "--nmea-serial", "--nmea-baud", "--sensor"},
      {"--lossless", "--no-gnss", "--quiet", "--help"});
  if (args.flag("--help")) {
    std::cout << "suma-hwdriver: `suma driver` with live sources (MRPT's drivers); see suma driver --help\n";
    return 0;
  }
  // An empty SOURCE is no source (systemd passes `${SUMA_SOURCE}` as one argument, empty or not).
  if (std::any_of(args.positionals().begin(), args.positionals().end(),
                  [](const std::string& p) { return !p.empty(); })) {
    throw UsageError(
        "a live source (--velodyne-udp, --velodyne-pcap, --nmea-file, --nmea-serial) takes no SOURCE");
  }
  const bool udp = args.value("--velodyne-udp").has_value(), pcap = args.value("--velodyne-pcap").has_value();
  const bool nmea_file = args.value("--nmea-file").has_value(),
             serial = args.value("--nmea-serial").has_value();
  if (udp && pcap) throw UsageError("--velodyne-udp and --velodyne-pcap exclude each other");
  if (nmea_file && serial) throw UsageError("--nmea-file and --nmea-serial exclude each other");
  if (!udp && !pcap && !nmea_file && !serial)
    throw UsageError("no live source given (see suma driver --help)");

  suma::deploy::useFixedMallocThresholds();  // a long-running process (decision 100)
  suma::deploy::DriverNodeOptions o;
  o.lossless = args.flag("--lossless");
  if (o.lossless && (udp || serial)) {
    throw UsageError(
        "--lossless needs a source that can wait (a pcap or NMEA file): a sensor on the wire does not");
  }
  if (!o.lossless && args.value("--window")) throw UsageError("--window needs --lossless");
  const int window = args.intValue("--window", 4);
  if (window < 1) throw UsageError("--window must be >= 1");
  o.window = static_cast<std::size_t>(window);
  o.resend_timeout_s = args.doubleValue("--resend-timeout", o.resend_timeout_s);
  o.end_timeout_s = args.doubleValue("--end-timeout", o.end_timeout_s);
  if (!(o.resend_timeout_s > 0.0) || o.end_timeout_s < 0.0) throw UsageError("timeouts must be positive");
  o.publish_gnss = !args.flag("--no-gnss");
  o.sensor = args.value("--sensor", "");
  const bool quiet = args.flag("--quiet");

  std::unique_ptr<suma::hwdrivers::VelodyneSource> velodyne;
  std::unique_ptr<suma::hwdrivers::NmeaSource> nmea;
  std::vector<suma::io::LiveSource*> sources;
  if (udp || pcap) {
    suma::hwdrivers::VelodyneOptions v;
    v.model = args.value("--velodyne-model", "VLP16");
    v.pcap_file = args.value("--velodyne-pcap", "");
    if (udp) {
      v.data_port = args.intValue("--velodyne-udp", 2368);
      v.position_port = args.intValue("--velodyne-position-port", 8308);
    } else if (args.value("--velodyne-position-port")) {
      throw UsageError("--velodyne-position-port needs --velodyne-udp");
    }
    v.device_ip = args.value("--velodyne-ip", "");
    v.calibration_file = args.value("--velodyne-calibration", "");
    v.pcap_rate = args.doubleValue("--rate", 1.0);
    if (v.pcap_rate < 0.0) throw UsageError("--rate must be >= 0");
    if (udp && args.value("--rate"))
      throw UsageError("--rate needs a capture (--velodyne-pcap): a sensor sets its own");
    velodyne = std::make_unique<suma::hwdrivers::VelodyneSource>(v);
    sources.push_back(velodyne.get());
  } else if (args.value("--rate") || args.value("--velodyne-model") || args.value("--velodyne-calibration")) {
    throw UsageError("--rate, --velodyne-model and --velodyne-calibration need a Velodyne source");
  }
  if (nmea_file || serial) {
    suma::hwdrivers::NmeaOptions n;
    n.file = args.value("--nmea-file", "");
    n.serial_port = args.value("--nmea-serial", "");
    n.baud = args.intValue("--nmea-baud", 4800);
    nmea = std::make_unique<suma::hwdrivers::NmeaSource>(n);
    sources.push_back(nmea.get());
  }

  const auto lcm = suma::cli::openLcm(args.value("--lcm", ""), "suma driver", !quiet);
  suma::cli::installStopHandlers();
  suma::deploy::DriverNode node(*lcm, o);
  std::atomic<bool> done{false};
  std::thread handler([&] {
    while (!done) {
      lcm->handleTimeout(50);
      if (suma::cli::stopRequested()) node.stop();
    }
  });
  if (!quiet) {
    for (const auto* s : sources) std::cerr << "suma driver: " << s->describe() << "\n";
  }
  const auto counters = [&] {
    std::vector<std::pair<std::string, std::int64_t>> c;
    if (velodyne) c = velodyne->counters();
    if (nmea) {
      const auto n = nmea->counters();
      c.insert(c.end(), n.begin(), n.end());
    }
    return c;
  };
  try {
    node.runLive(sources, velodyne ? "velodyne" : "gnss", counters);
  } catch (...) {
    done = true;
    handler.join();
    throw;
  }
  done = true;
  handler.join();
  const auto s = node.stats();
  if (!quiet) {
    std::cerr << "suma driver: " << s.scans_published << " scans published (" << s.scans_resent
              << " resent), " << s.gnss_published << " GNSS fixes, " << s.gnss_rejected << " rejected";
    for (const auto& [why, n] : s.gnss_rejected_by) std::cerr << "; " << n << " " << why;
    std::cerr << "; end " << (s.end_acknowledged ? "acknowledged" : "NOT acknowledged") << "\n";
    for (const auto& [name, value] : counters()) std::cerr << "suma driver: " << name << " " << value << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    return run(args);
  } catch (const UsageError& e) {
    std::cerr << "suma driver: " << e.what() << "\n";
    return 2;
  } catch (const suma::Error& e) {
    std::cerr << "suma driver: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "suma driver: unexpected error: " << e.what() << "\n";
    return 1;
  }
}
