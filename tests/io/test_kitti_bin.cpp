#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/io/kitti_bin.hpp"
#include "test_data.hpp"

namespace suma::io {

namespace {

std::filesystem::path tmpDir() {
  const auto d = std::filesystem::temp_directory_path() / "suma_test_io";
  std::filesystem::create_directories(d);
  return d;
}

void writeRaw(const std::string& path, const std::vector<float>& values, std::size_t extra_bytes = 0) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * 4));
  for (std::size_t i = 0; i < extra_bytes; ++i) out.put('\0');
}

void expectInputError(const std::string& path, std::int64_t frame, const std::string& needle) {
  try {
    readKittiBin(path, frame);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.frame(), frame);
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame " + std::to_string(frame)), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(KittiBin, RoundTripIsBitExact) {
  Scan s;
  s.points = {{1.5f, -2.25f, 0.125f, 0.5f}, {1e-7f, 3e5f, -0.0f, 1.0f}};
  const auto path = (tmpDir() / "rt.bin").string();
  writeKittiBin(path, s);
  const Scan r = readKittiBin(path);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(std::memcmp(r.points.data(), s.points.data(), 32), 0);
}

TEST(KittiBin, TruncatedFileNamesFileAndFrame) {
  const auto path = (tmpDir() / "trunc.bin").string();
  writeRaw(path, {1, 2, 3, 4, 5, 6}, 0);  // 24 bytes: one and a half points
  expectInputError(path, 7, "not a multiple of 16");
}

TEST(KittiBin, NanAndInfAreRejected) {
  const auto path = (tmpDir() / "nan.bin").string();
  writeRaw(path, {1, 2, 3, 0.5f, NAN, 1, 1, 0.5f});
  expectInputError(path, 3, "point 1");
  writeRaw(path, {1, 2, INFINITY, 0.5f});
  expectInputError(path, 4, "NaN or infinite");
}

TEST(KittiBin, EmptyFileIsAnEmptyScan) {
  const auto path = (tmpDir() / "empty.bin").string();
  writeRaw(path, {});
  EXPECT_TRUE(readKittiBin(path, 0).points.empty());
}

TEST(KittiBin, MissingFileAndDirectory) {
  expectInputError((tmpDir() / "nope.bin").string(), 2, "cannot open");
  EXPECT_THROW(listKittiBins((tmpDir() / "no_dir").string()), InputError);
}

TEST(KittiBin, ListsBinFilesSorted) {
  const auto d = tmpDir() / "list";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  for (const char* n : {"0000000002.bin", "0000000000.bin", "0000000001.bin", "notes.txt"}) {
    std::ofstream(d / n).put('\0');
  }
  const auto files = listKittiBins(d.string());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_NE(files[0].find("0000000000.bin"), std::string::npos);
  EXPECT_NE(files[2].find("0000000002.bin"), std::string::npos);
}

TEST(KittiBin, RealKittiScanHasPlausibleValues) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto files = listKittiBins(drive + "/velodyne_points/data");
  EXPECT_EQ(files.size(), 22u);  // data README: 22 scans
  const Scan s = readKittiBin(files.front(), 0);
  EXPECT_GT(s.points.size(), 100000u);
  for (const Point& p : s.points) {
    ASSERT_LT(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), 130.0f);
    ASSERT_GE(p.intensity, 0.0f);
    ASSERT_LE(p.intensity, 1.0f);
  }
}

TEST(Versions, MrptIsReported) { EXPECT_EQ(mrptVersion().rfind("2.", 0), 0u) << mrptVersion(); }

}  // namespace suma::io
