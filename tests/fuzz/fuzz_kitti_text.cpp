// libFuzzer target: the KITTI text parsers (calibration files, OXTS records and timestamps, times.txt)
// and the trajectory readers (KITTI, TUM, format detection). The first byte picks the parser, the rest
// is the file (OXTS: timestamps.txt, a 0x01 byte, then the record). A parser may throw suma::Error;
// anything else is a finding. Inputs are written to a file in a private directory under TMPDIR.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "kitti_common.hpp"
#include "oxts.hpp"
#include "suma/core/errors.hpp"
#include "suma/io/trajectory_io.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& workDir() {
  static const fs::path dir = [] {
    const char* t = std::getenv("TMPDIR");
    fs::path d = fs::path(t && *t ? t : "/tmp") / ("suma-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d / "oxts" / "data");
    return d;
  }();
  return dir;
}

void put(const fs::path& p, const char* data, std::size_t n) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(data, static_cast<std::streamsize>(n));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size < 1) return 0;
  const char* text = reinterpret_cast<const char*>(bytes + 1);
  const std::size_t n = size - 1;
  const fs::path file = workDir() / "input.txt";
  try {
    switch (bytes[0] % 6) {
      case 0:
        put(file, text, n);
        for (const auto& [key, count] : {std::pair<const char*, std::size_t>{"Tr", 12},
                                         {"R", 9},
                                         {"T", 3},
                                         {"P0", 12},
                                         {"S_rect_00", 2}})
          (void)suma::io::detail::calibValues(file.string(), key, count);
        break;
      case 1: {
        const std::string all(text, n);
        const std::size_t cut = all.find('\x01');
        const std::string times = all.substr(0, cut),
                          record = cut == std::string::npos ? "" : all.substr(cut + 1);
        put(workDir() / "oxts" / "timestamps.txt", times.data(), times.size());
        put(workDir() / "oxts" / "data" / "0000000000.txt", record.data(), record.size());
        const auto r = suma::io::detail::readOxts((workDir() / "oxts").string());
        (void)suma::io::detail::oxtsGpsPoses(r);
        (void)suma::io::detail::oxtsInsPoses(r);
        break;
      }
      case 2:
        put(file, text, n);
        (void)suma::io::readKittiTimes(file.string());
        break;
      case 3:
        put(file, text, n);
        (void)suma::io::readKittiPoses(file.string());
        break;
      case 4:
        put(file, text, n);
        (void)suma::io::readTumTrajectory(file.string());
        break;
      default:
        put(file, text, n);
        (void)suma::io::readTrajectory(file.string(), suma::io::detectTrajectoryFormat(file.string()));
        break;
    }
  } catch (const suma::Error&) {
    // refused with a message: the contract
  }
  return 0;
}
