// suma convert: any scan source (KITTI raw / odometry, MRPT rawlog) -> MRPT rawlog.
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "args.hpp"
#include "commands.hpp"
#include "suma/io/rawlog_writer.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma convert INPUT --out FILE.rawlog [options]

Writes INPUT as an MRPT rawlog (gzip, observation-only): every scan as a CObservationPointCloud
(CPointsMapXYZI, the float32 points and intensities bit for bit), every GNSS fix as a CObservationGPS
(GGA), in time order. INPUT is a KITTI raw drive directory, a KITTI odometry sequence directory or an
MRPT .rawlog. See docs/io-rawlog.md.

  --out FILE                   the rawlog to write (its name must contain .rawlog)
  --force                      replace FILE if it exists
  --sensor-label L             rawlog INPUT: the LiDAR to convert (needed when it has several)
  --no-kitti-vertical-correction  KITTI INPUT as its files hold it: by default every point's
                               elevation is raised by 0.205 deg (KITTI's HDL-64E intrinsic error,
                               decision 116), as suma run reads KITTI
)";

std::string humanSize(std::uintmax_t bytes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  if (bytes >= (1u << 20)) {
    out << static_cast<double>(bytes) / (1u << 20) << " MiB";
  } else {
    out << static_cast<double>(bytes) / 1024.0 << " KiB";
  }
  return out.str();
}

/// One line on a terminal, rewritten in place; nothing when stderr is not a terminal.
io::RawlogProgressFn terminalProgress() {
  if (!isatty(fileno(stderr))) return {};
  return [](std::size_t done, std::size_t total) {
    const double percent = 100.0 * static_cast<double>(done) / static_cast<double>(total);
    std::cerr << "\rconverting: " << done << " / " << total << " scans (" << std::fixed
              << std::setprecision(0) << percent << " %)" << std::flush;
    if (done == total) std::cerr << "\n";
  };
}

}  // namespace

int cmdConvert(const std::vector<std::string>& argv) {
  Args args(argv, {"--out", "--sensor-label"},
            {"--force", "--kitti-vertical-correction", "--no-kitti-vertical-correction", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("expected one INPUT (see --help)");
  const auto out = args.value("--out");
  if (!out || out->empty()) throw UsageError("--out FILE.rawlog is required (see --help)");
  if (std::filesystem::path(*out).filename().string().find(".rawlog") == std::string::npos) {
    throw UsageError("--out " + *out + ": the name must contain .rawlog (how suma and MRPT know rawlogs)");
  }
  std::error_code ec;
  if (std::filesystem::exists(*out, ec) && !args.flag("--force")) {
    throw UsageError(*out + " exists; use --force to replace it");
  }

  io::SourceOptions options;
  options.sensor_label = args.value("--sensor-label", "");
  options.kitti_vertical_correction = !args.flag("--no-kitti-vertical-correction");
  const auto src = io::openSource(args.positionals()[0], options);
  std::cout << "input:   " << src->describe() << "\n" << std::flush;

  const io::RawlogProgressFn progress = terminalProgress();
  try {
    io::writeRawlog(*src, *out, {}, progress);
  } catch (...) {
    if (progress) std::cerr << "\n";  // end the progress line before main() prints the error
    throw;
  }
  std::cout << "scans:   " << src->size() << " written (sensor label '" << src->sensorLabel() << "')\n"
            << "gnss:    " << src->gnss().size() << " fixes written\n"
            << "output:  " << *out << " (" << humanSize(std::filesystem::file_size(*out)) << ")\n";
  return 0;
}

}  // namespace suma::cli
