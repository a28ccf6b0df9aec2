#pragma once
// MRPT rawlog output (`suma convert`), and the rawlog GNSS reader. No MRPT header here: MRPT stays
// inside the io module's .cpp files. Formats and decisions: docs/io-rawlog.md.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "suma/core/gnss.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::io {

struct RawlogWriteOptions {
  /// Sensor label of the written point clouds; empty: the source's sensorLabel().
  std::string lidar_sensor_label;
  /// Sensor label of the written CObservationGPS objects.
  std::string gnss_sensor_label = "gnss";
  /// gzip level, 1 (fast, MRPT's default) .. 9 (smallest); 0 writes a plain (uncompressed) rawlog.
  int compression_level = 1;
  /// Write the sensory-frame form (an empty CActionCollection, then a CSensoryFrame holding one
  /// observation, per observation) instead of the observation-only form.
  bool sensory_frames = false;
};

/// Called after each scan is written with (scans written, scans in total).
using RawlogProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Writes `src` as an (observation-only, gzip-compressed by default) MRPT rawlog: every scan as a
/// CObservationPointCloud holding a CPointsMapXYZI (the scan's float32 x, y, z, intensity, bit for
/// bit; per-point times are not kept), every GNSS fix as a CObservationGPS with a GGA message, in
/// time order. Writes `path`.partial and renames it at the end, so a failure never leaves a
/// half-written `path`; an existing `path` is replaced. Throws what the source throws for a bad scan
/// (InputError) and suma::Error when the output cannot be written.
void writeRawlog(const ScanSource& src, const std::string& path, const RawlogWriteOptions& opts = {},
                 const RawlogProgressFn& progress = {});

/// One GNSS fix of a rawlog with the receiver's sensor label.
struct RawlogGnssFix {
  std::string sensor_label;
  GnssFix fix;
};

/// Every GNSS fix of an MRPT rawlog (CObservationGPS with a GGA or Novatel BESTPOS message), in time
/// order, from any rawlog form; the file needs no LiDAR. Throws InputError for a missing, corrupt or
/// truncated file. openSource()'s gnss() returns the same fixes without their labels.
std::vector<RawlogGnssFix> readRawlogGnss(const std::string& path);

}  // namespace suma::io
