#pragma once
// Real KITTI data for tests: unpacked from ../shared/data (or $SUMA_DATA_DIR) into the build tree by
// the ctest fixture `unpack_kitti_data`. Absent data skips a test locally and fails it when CI=true.
#include <string>

#include <gtest/gtest.h>

namespace suma::test {

/// Root of the unpacked data ($SUMA_TEST_DATA_DIR, else the build tree's testdata/).
std::string testDataDir();

/// Path of a KITTI raw drive directory, e.g. "2011_09_26_drive_0048_sync", or "" if absent.
std::string kittiRawDrive(const std::string& drive);

/// Path of a file of the real sensor captures (real_sensor_captures.tar.xz, unpacked like the KITTI
/// archives), e.g. "velodyne/sample_velodyne_vlp16_gps.pcap", or "" if absent.
std::string realCapture(const std::string& relative);

/// True when running in CI (CI=true): missing data is then a failure, not a skip.
bool inCi();

}  // namespace suma::test

/// Sets `var` to the drive's path, or skips (locally) / fails (CI) the current test.
// NOLINTBEGIN(bugprone-macro-parentheses): `var` is the name of the variable the macro declares
#define SUMA_REQUIRE_KITTI_DRIVE(var, drive)                                                           \
  const std::string var = ::suma::test::kittiRawDrive(drive);                                          \
  if (var.empty()) {                                                                                   \
    const std::string why_ = std::string("KITTI drive ") + drive + " not found under " +               \
                             ::suma::test::testDataDir() +                                             \
                             " (put the archives in ../shared/data or set SUMA_DATA_DIR, then rerun)"; \
    if (::suma::test::inCi()) FAIL() << why_ << "; CI=true, so this is a failure";                     \
    GTEST_SKIP() << why_;                                                                              \
  }
// NOLINTEND(bugprone-macro-parentheses)

/// Sets `var` to the capture file's path, or skips (locally) / fails (CI) the current test.
// NOLINTBEGIN(bugprone-macro-parentheses): `var` is the name of the variable the macro declares
#define SUMA_REQUIRE_CAPTURE(var, relative)                                                                 \
  const std::string var = ::suma::test::realCapture(relative);                                              \
  if (var.empty()) {                                                                                        \
    const std::string why_ = std::string("real sensor capture ") + relative + " not found under " +         \
                             ::suma::test::testDataDir() +                                                  \
                             "/real_sensor_captures (put real_sensor_captures.tar.xz in ../shared/data or " \
                             "set SUMA_DATA_DIR, then rerun)";                                              \
    if (::suma::test::inCi()) FAIL() << why_ << "; CI=true, so this is a failure";                          \
    GTEST_SKIP() << why_;                                                                                   \
  }
// NOLINTEND(bugprone-macro-parentheses)
