#include "test_data.hpp"

#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace suma::test {

std::string testDataDir() {
  if (const char* d = std::getenv("SUMA_TEST_DATA_DIR"); d && *d) return d;
  return SUMA_TEST_DATA_DIR;
}

std::string kittiRawDrive(const std::string& drive) {
  const std::string date = drive.substr(0, 10);
  const std::filesystem::path p = std::filesystem::path(testDataDir()) / date / drive;
  std::error_code ec;
  return std::filesystem::is_directory(p / "velodyne_points" / "data", ec) ? p.string() : std::string();
}

std::string realCapture(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(testDataDir()) / "real_sensor_captures" / relative;
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) ? p.string() : std::string();
}

bool inCi() {
  const char* ci = std::getenv("CI");
  return ci && (std::strcmp(ci, "true") == 0 || std::strcmp(ci, "1") == 0);
}

}  // namespace suma::test
