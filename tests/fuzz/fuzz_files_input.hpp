#pragma once
// One input of the file-reader fuzz target (tests/fuzz/fuzz_files.cpp), shared with the regression
// test (tests/fuzz/test_regressions.cpp): the file readers a user's data goes through: KITTI .bin scans,
// times.txt, trajectories (KITTI poses, TUM, and the format detection), gnss.csv, the YAML configurations
// (pipeline and sensor). The first byte picks the reader; the rest is the file, written to a
// temporary file (the readers take paths). Readers may throw suma::Error (a typed, named error:
// the mains print it and exit non-zero); a crash, a hang, a sanitizer report or any other exception
// (an untyped one would reach the user as "std::invalid_argument: stod") is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <unistd.h>

#include "suma/config/pipeline_yaml.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/io/gnss_csv.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::fuzz {

namespace detail {

inline std::string tempPath(const char* suffix) {
  static const std::string base = [] {
    const char* dir = std::getenv("SUMA_FUZZ_TMP");
    return std::string(dir ? dir : "/tmp") + "/suma_fuzz_" + std::to_string(::getpid());
  }();
  return base + suffix;
}

inline void writeFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

}  // namespace detail

inline int fuzzFilesInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 9;
  static const char* suffixes[] = {".bin", ".txt", ".txt", ".txt", ".txt", ".csv", ".yaml", ".yaml", ".txt"};
  const std::string path = detail::tempPath(suffixes[which]);
  detail::writeFile(path, data + 1, size - 1);
  using namespace suma;
  try {
    switch (which) {
      case 0:
        (void)io::readKittiBin(path, 0);
        break;
      case 1:
        (void)io::readKittiTimes(path);
        break;
      case 2:
        (void)io::readKittiPoses(path);
        break;
      case 3:
        (void)io::readTumTrajectory(path);
        break;
      case 4:
        (void)io::readTrajectory(path, io::detectTrajectoryFormat(path));
        break;
      case 5:
        (void)io::readGnssCsv(path);
        break;
      case 6: {
        pipeline::PipelineConfig c;
        config::loadPipelineYaml(path, c);
        break;
      }
      case 7:
        (void)config::loadSensorYaml(path);
        break;
      default:
        (void)io::readKittiTimes(path);
        break;
    }
  } catch (const suma::Error&) {
    // refused with a typed, named error: what a user should get
  } catch (const std::exception& e) {
    std::fprintf(stderr, "untyped exception from reader %d: %s\n", which, e.what());
    std::remove(path.c_str());
    std::abort();
  }
  std::remove(path.c_str());
  return 0;
}

}  // namespace suma::fuzz
