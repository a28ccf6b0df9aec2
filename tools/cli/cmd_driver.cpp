// suma driver: the driver shim of a live deployment (deploy::DriverNode): an offline source's scans
// (and GNSS fixes) on LCM, at the recording's rate, a multiple, or lossless.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <thread>

#include <unistd.h>

#include "args.hpp"
#include "commands.hpp"
#include "lcm_process.hpp"
#include "suma/core/errors.hpp"
#include "suma/deploy/driver_node.hpp"
#include "suma/deploy/lcm_log_source.hpp"
#include "suma/deploy/process_resources.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma driver SOURCE [options]

The driver shim of a live deployment (docs/deployment.md): publishes every scan of SOURCE (a KITTI
odometry sequence, a KITTI raw drive, an MRPT .rawlog: what `suma run` reads; or an LCM log that
lcm-logger recorded: its SUMA_SCAN and SUMA_GNSS messages, replayed) as scan_t on
SUMA_SCAN, the source's GNSS fixes (KITTI raw OXTS, rawlog GPS) as gnss_t on SUMA_GNSS, a status
(SUMA_STATUS) every second, and at the end scan_end_t on SUMA_SCAN_END (repeated until the odometry
answers, at most --end-timeout seconds).

  --lcm URL              LCM provider (default: LCM's, or $LCM_DEFAULT_URL); 2 MB scans over udpm
                         need recv_buf_size=4194304 in the receivers' URL (docs/deployment.md)
  --rate R               R times the recording's rate (default 1: its timestamps honoured);
                         0: as fast as it reads. Never waits for the odometry.
  --lossless             at most --window scans unacknowledged (scan_ack_t on SUMA_SCAN_ACK); waits
                         for the odometry (run it with --lossless too) and resends what it has not
                         acknowledged after --resend-timeout: an offline replay that loses nothing
  --window N             scans in flight in --lossless mode (default 4)
  --no-resume            --lossless: start at the first scan even when the odometry already holds
                         some (by default a restarted driver waits up to 1.5 s for the odometry's
                         acknowledgement and goes on after the scans it holds: docs/deployment.md)
  --resend-timeout S     --lossless: resend when the acknowledgement has not moved for S (default 2)
  --end-timeout S        how long to repeat the end of the stream without an answer (default 30)
  --max-scans N          publish at most N scans
  --sensor-label L       MRPT rawlogs: which LiDAR
  --no-kitti-vertical-correction  KITTI input as the files hold it (default: elevations raised by
                         0.205 deg, as suma run reads KITTI; decision 116)
  --no-gnss              publish no gnss_t
  --status-period S      seconds between two status_t (default 1)
  --quiet                no start and stop lines on stderr

Live sources, through MRPT's own drivers (libmrpt-hwdrivers; run by suma-hwdriver, the binary
beside suma, so that suma itself does not load MRPT's ~330 driver libraries); no SOURCE then:
  --velodyne-udp PORT    a Velodyne on the network: its data packets on UDP PORT (the sensor's 2368)
                         and position packets on --velodyne-position-port (8308), MRPT's
                         CVelodyneScanner; each full rotation -> scan_t (per-point times from the
                         packets), each $GPRMC of a position packet -> gnss_t (no altitude)
  --velodyne-pcap FILE   the same packets from a pcap capture (MRPT's pcap reader); --rate R: one
                         rotation per 100/R ms (MRPT's pacing of a 600 rpm sensor), 0: as fast as read;
                         --lossless works here (a file can wait)
  --velodyne-model M     VLP16 (default), HDL32 or HDL64
  --velodyne-calibration FILE  the sensor's db.xml (default: MRPT's calibration of the model)
  --velodyne-ip IP       only packets from this sender
  --nmea-serial DEV      an NMEA 0183 receiver on a serial port (MRPT's CSerialPort), --nmea-baud N
                         (default 4800); or --nmea-file FILE, a log of its sentences. Each sentence
                         through MRPT's NMEA parser (CGPSInterface); GGA + RMC of one time = one fix
                         (position, GGA quality, satellites, HDOP, RMC status) -> gnss_t. Rejected,
                         counted by reason and not published: bad checksums, sentences MRPT cannot
                         parse (empty fields), status V, quality 0 / 6 / 7 (geo's screening)
  MRPT 2.5.8 decodes the first of the two firing sequences of each block only: a VLP-16 rotation has
  ~900 columns of 0.4 deg (run suma odometry --config docs/sensor-vlp16-mrpt.yaml), an HDL-32E its
  lasers 0-15, an HDL-64E its lasers 0-15 and 32-47; its UDP loop takes ~1000 packets/s (a VLP-16's
  754; not an HDL-32E's 1808 nor an HDL-64E's ~3480: read those from a pcap).
  A Velodyne and an NMEA receiver may run together. The first rotation is dropped when it is partial
  (listening began mid-rotation); the last, unfinished one of a capture too. A first rotation and any
  without a GPS time are stamped with the host's clock on arrival (MRPT).

SIGINT / SIGTERM: stops publishing, announces the end, exits 0.
)";

/// The live-source options: `suma driver` hands such a command line to suma-hwdriver.
bool wantsLiveSource(const std::vector<std::string>& argv) {
  for (const auto& a : argv) {
    for (const char* o : {"--velodyne-udp", "--velodyne-pcap", "--nmea-file", "--nmea-serial"}) {
      if (a == o || a.rfind(std::string(o) + "=", 0) == 0) return true;
    }
  }
  return false;
}

/// Replaces this process by suma-hwdriver (beside this binary) with the same options.
[[noreturn]] void execHwDriver(const std::vector<std::string>& argv) {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw Error("suma driver: cannot find its own binary (/proc/self/exe)");
  std::string path(self, static_cast<std::size_t>(n));
  path = path.substr(0, path.rfind('/') + 1) + "suma-hwdriver";
  std::vector<std::string> args{path};
  args.insert(args.end(), argv.begin(), argv.end());
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  ::execv(path.c_str(), cargs.data());
  throw Error("live sources need " + path +
              " (built with suma when libmrpt-hwdrivers-dev is installed; tools/suma setup installs it): " +
              std::strerror(errno));
}

}  // namespace

int cmdDriver(const std::vector<std::string>& argv) {
  if (wantsLiveSource(argv) && std::find(argv.begin(), argv.end(), "--help") == argv.end())
    execHwDriver(argv);
  const Args args(argv,
                  {"--lcm", "--rate", "--window", "--resend-timeout", "--end-timeout", "--max-scans",
                   "--sensor-label", "--status-period"},
                  {"--lossless", "--no-resume", "--no-gnss", "--kitti-vertical-correction",
                   "--no-kitti-vertical-correction", "--quiet", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 1) {
    throw UsageError("expected one SOURCE or a live source (see suma driver --help)");
  }
  deploy::useFixedMallocThresholds();  // a long-running process: freed big blocks go back (decision 100)
  deploy::DriverNodeOptions o;
  o.lossless = args.flag("--lossless");
  if (o.lossless && args.value("--rate")) throw UsageError("--rate and --lossless exclude each other");
  if (!o.lossless && args.value("--window")) throw UsageError("--window needs --lossless");
  if (!o.lossless && args.flag("--no-resume")) throw UsageError("--no-resume needs --lossless");
  if (args.flag("--no-resume")) o.resume_wait_s = 0.0;
  o.rate = args.doubleValue("--rate", 1.0);
  if (o.rate < 0.0) throw UsageError("--rate must be >= 0");
  const int window = args.intValue("--window", 4);
  if (window < 1) throw UsageError("--window must be >= 1");
  o.window = static_cast<std::size_t>(window);
  o.resend_timeout_s = args.doubleValue("--resend-timeout", o.resend_timeout_s);
  o.end_timeout_s = args.doubleValue("--end-timeout", o.end_timeout_s);
  if (!(o.resend_timeout_s > 0.0) || o.end_timeout_s < 0.0) throw UsageError("timeouts must be positive");
  const int max_scans = args.intValue("--max-scans", -1);
  if (max_scans == 0 || max_scans < -1) throw UsageError("--max-scans must be >= 1");
  o.max_scans = max_scans < 0 ? 0 : static_cast<std::size_t>(max_scans);
  o.publish_gnss = !args.flag("--no-gnss");
  o.status_period_s = args.doubleValue("--status-period", o.status_period_s);
  if (!(o.status_period_s > 0.0)) throw UsageError("--status-period must be positive");
  const bool quiet = args.flag("--quiet");

  io::SourceOptions so;
  so.sensor_label = args.value("--sensor-label", "");
  so.kitti_vertical_correction = !args.flag("--no-kitti-vertical-correction");
  const auto source = deploy::openDriverSource(args.positionals()[0], so);

  const auto lcm = openLcm(args.value("--lcm", ""), "suma driver", !quiet);
  installStopHandlers();
  deploy::DriverNode node(*lcm, o);
  std::atomic<bool> done{false};
  std::thread handler([&] {
    while (!done) {
      lcm->handleTimeout(50);
      if (stopRequested()) node.stop();
    }
  });
  if (!quiet) {
    std::cerr << "suma driver: " << source->describe() << "; "
              << (o.lossless   ? "lossless, window " + std::to_string(o.window)
                  : o.rate > 0 ? "rate x" + std::to_string(o.rate)
                               : std::string("as fast as read"))
              << "\n";
  }
  try {
    node.run(*source);
  } catch (...) {
    done = true;
    handler.join();
    throw;
  }
  done = true;
  handler.join();
  const auto s = node.stats();
  if (!quiet) {
    if (s.scans_resumed > 0) {
      std::cerr << "suma driver: resumed: the odometry held scans 0.." << s.scans_resumed - 1
                << " already (not sent again)\n";
    }
    std::cerr << "suma driver: " << s.scans_published << " scans published (" << s.scans_resent << " resent, "
              << s.scans_unreadable << " unreadable), " << s.gnss_published
              << " GNSS fixes, acknowledged up to " << s.acked_seq << ", end "
              << (s.end_acknowledged ? "acknowledged" : "NOT acknowledged") << "\n";
    if (s.latency.count() > 0) {  // quantiles within 1 % (a bounded histogram: a live driver runs for days)
      std::cerr << "suma driver: publish -> pose latency over " << s.latency.count() << " poses: p50 "
                << s.latency.quantile(0.5) << " ms, p95 " << s.latency.quantile(0.95) << " ms, max "
                << s.latency.max() << " ms\n";
    }
    if (!node.lastError().empty()) std::cerr << "suma driver: last error: " << node.lastError() << "\n";
  }
  return 0;
}

}  // namespace suma::cli
