#pragma once
// One input of the rawlog fuzz target (tests/fuzz/fuzz_rawlog.cpp), shared with the regression test
// (tests/fuzz/test_regressions.cpp): the bytes are an MRPT rawlog (plain or gzip) given to suma's
// rawlog reader as a user's .rawlog file (io::openSource: the index of the LiDAR observations and
// GNSS fixes, MRPT's deserialisation of every object), then up to 8 of its scans read (MRPT's
// Velodyne decoding, point clouds, rotating scans) and its GNSS fixes. The reader may throw
// suma::Error (a typed error naming the file and frame); a crash, a hang, a sanitizer report, any
// other exception or a scan that breaks ScanSource's promises (no points, a NaN) is a bug.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <unistd.h>

#include "suma/core/errors.hpp"
#include "suma/io/scan_source.hpp"

namespace suma::fuzz {

inline int fuzzRawlogInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = [] {
    const char* dir = std::getenv("SUMA_FUZZ_TMP");
    return std::string(dir ? dir : "/tmp") + "/suma_fuzz_rawlog_" + std::to_string(::getpid()) + ".rawlog";
  }();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    const auto source = io::openSource(path);
    const std::size_t n = source->size() < 8 ? source->size() : 8;
    for (std::size_t i = 0; i < n; ++i) {
      try {
        const Scan scan = source->read(i);
        if (scan.points.empty()) {
          std::fprintf(stderr, "rawlog scan %zu: read() returned no points\n", i);
          std::abort();
        }
        for (const Point& p : scan.points) {
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
              !std::isfinite(p.intensity)) {
            std::fprintf(stderr, "rawlog scan %zu: read() returned a NaN or infinite point\n", i);
            std::abort();
          }
        }
        if (!scan.time_offset_s.empty() && scan.time_offset_s.size() != scan.points.size()) {
          std::fprintf(stderr, "rawlog scan %zu: %zu point times for %zu points\n", i,
                       scan.time_offset_s.size(), scan.points.size());
          std::abort();
        }
        (void)source->timestamp(i);
      } catch (const suma::Error&) {
        // one bad scan: the others are still read
      }
    }
    (void)source->gnss();
    (void)source->sensorHint();
    (void)source->describe();
  } catch (const suma::Error&) {
    // refused with a typed, named error: what a user should get
  } catch (const std::exception& e) {
    std::fprintf(stderr, "untyped exception from the rawlog reader: %s\n", e.what());
    std::remove(path.c_str());
    std::abort();
  }
  std::remove(path.c_str());
  return 0;
}

}  // namespace suma::fuzz
