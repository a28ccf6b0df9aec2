// KITTI odometry and raw sources on the real drives of ../shared/data, and their bad-input errors.
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/core/sensor_fit.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/io/prefetcher.hpp"
#include "suma/io/scan_source.hpp"
#include "test_data.hpp"

namespace suma::io {

namespace {

namespace fs = std::filesystem;

// One directory per test and process: ctest runs tests in parallel processes.
fs::path freshDir(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d =
      fs::temp_directory_path() / "suma_test_sources" /
      (std::string(test->test_suite_name()) + "." + test->name() + "." + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

double pathLength(const Trajectory& t) {
  double len = 0.0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    len += (t[i].T_world_sensor.translation() - t[i - 1].T_world_sensor.translation()).norm();
  }
  return len;
}

std::string row3x4(const Eigen::Isometry3d& T) {
  std::ostringstream s;
  s << std::setprecision(17);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) s << (r || c ? " " : "") << T.matrix()(r, c);
  }
  return s.str();
}

// Builds a KITTI odometry sequence (sequences/07 + poses/07.txt) from the real raw drive 0048:
// the same scans, times relative to the first, Tr from the raw calibration, and the raw drive's GPS
// ground truth moved into the cam0 frame by hand (P_cam = Tr P_velo Tr^-1).
fs::path makeOdometrySequence(const std::string& drive, const ScanSource& raw, std::size_t poses_lines) {
  const fs::path root = freshDir("odometry");
  const fs::path seq = root / "sequences" / "07";
  fs::create_directories(seq / "velodyne");
  fs::create_directories(root / "poses");
  const auto bins = listKittiBins(drive + "/velodyne_points/data");
  std::ofstream times(seq / "times.txt");
  for (std::size_t i = 0; i < bins.size(); ++i) {
    std::ostringstream name;
    name << std::setw(6) << std::setfill('0') << i << ".bin";
    fs::create_symlink(bins[i], seq / "velodyne" / name.str());
    times << std::setprecision(17) << raw.timestamp(i) - raw.timestamp(0) << "\n";
  }
  const Eigen::Isometry3d Tr = *raw.T_cam0_velo();
  std::ofstream(seq / "calib.txt") << "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: " << row3x4(Tr) << "\n";
  std::ofstream poses(root / "poses" / "07.txt");
  const Trajectory gt = raw.groundTruth().at(0).poses;
  for (std::size_t i = 0; i < poses_lines; ++i) {
    poses << row3x4(Tr * gt[i % gt.size()].T_world_sensor * Tr.inverse()) << "\n";
  }
  return seq;
}

template <typename F>
void expectInputError(F&& f, const std::string& file_part, const std::string& needle) {
  try {
    f();
    FAIL() << "expected InputError containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find(file_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(KittiRaw, Drive0048ScansTimesAndCalibration) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = openSource(drive);
  ASSERT_EQ(src->size(), 22u);  // data README
  EXPECT_EQ(src->sensorLabel(), "velodyne");
  // velodyne_points/timestamps.txt line 1: 2011-09-26 14:14:10.901404805 UTC; `date -u -d
  // "2011-09-26 14:14:10" +%s` = 1317046450.
  EXPECT_NEAR(src->timestamp(0), 1317046450.901404805, 1e-6);
  EXPECT_NEAR(src->timestamp(1) - src->timestamp(0), 0.103395697, 1e-6);
  const Scan s = src->read(3);
  EXPECT_GT(s.points.size(), 100000u);
  EXPECT_DOUBLE_EQ(s.timestamp_s, src->timestamp(3));
  // Tr maps the velodyne's forward axis (x) onto the camera's optical axis (z).
  ASSERT_TRUE(src->T_cam0_velo().has_value());
  EXPECT_GT((src->T_cam0_velo()->linear() * Eigen::Vector3d::UnitX()).z(), 0.999);
}

TEST(KittiRaw, Drive0048GroundTruthReferences) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = openSource(drive);
  const auto gt = src->groundTruth();
  ASSERT_EQ(gt.size(), 2u);
  EXPECT_EQ(gt[0].name, "oxts_gps");
  EXPECT_EQ(gt[1].name, "oxts_ins");
  for (const GroundTruth& g : gt) {
    SCOPED_TRACE(g.name);
    ASSERT_EQ(g.poses.size(), 22u);
    // Identity up to the rounding of composing Mercator coordinates of ~5e6 m.
    EXPECT_LT(g.poses[0].T_world_sensor.translation().norm(), 1e-8);
    EXPECT_TRUE(g.poses[0].T_world_sensor.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    // The data README: a 17 m straight drive; the car moves along the velodyne's +x axis.
    EXPECT_NEAR(pathLength(g.poses), 17.0, 2.0);
    const Eigen::Vector3d end = g.poses.back().T_world_sensor.translation();
    EXPECT_GT(end.x(), 15.0);
    EXPECT_LT(std::abs(end.y()), 1.5);
    EXPECT_LT(std::abs(end.z()), 1.0);
    EXPECT_DOUBLE_EQ(g.poses[5].timestamp_s, src->timestamp(5));
  }
  // Same orientation in both references; positions agree to the GPS's accuracy class.
  EXPECT_TRUE(
      gt[0].poses[10].T_world_sensor.linear().isApprox(gt[1].poses[10].T_world_sensor.linear(), 1e-9));
  EXPECT_LT(
      (gt[0].poses.back().T_world_sensor.translation() - gt[1].poses.back().T_world_sensor.translation())
          .norm(),
      1.0);
}

TEST(KittiRaw, Drive0048OxtsAsGnssFixes) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto fixes = openSource(drive)->gnss();
  ASSERT_EQ(fixes.size(), 22u);
  // oxts/data/0000000000.txt: lat 49.030860615858, lon 8.3397493123379, alt 114.53007507324,
  // pos_accuracy 0.11751595636338, (vel_accuracy, navstat 4,) numsats 7, posmode 5.
  EXPECT_DOUBLE_EQ(fixes[0].latitude_deg, 49.030860615858);
  EXPECT_DOUBLE_EQ(fixes[0].longitude_deg, 8.3397493123379);
  EXPECT_DOUBLE_EQ(fixes[0].altitude_m, 114.53007507324);
  EXPECT_DOUBLE_EQ(fixes[0].horizontal_accuracy_m, 0.11751595636338);
  EXPECT_EQ(fixes[0].num_satellites, 7);  // the data README: 7 satellites
  EXPECT_EQ(fixes[0].fix_mode, 5);
  EXPECT_EQ(fixes[0].quality, gnss_quality::kRtkFloat);  // OXTS posmode 5: RTK float (data README)
  EXPECT_DOUBLE_EQ(fixes[0].roll_rad, 0.050175);
  EXPECT_DOUBLE_EQ(fixes[0].pitch_rad, 0.003312);
  // The IMU in the velodyne frame (calib_imu_to_velo.txt T): the antenna lever arm.
  const auto T = openSource(drive)->T_sensor_gnss();
  ASSERT_TRUE(T);
  EXPECT_DOUBLE_EQ(T->translation().x(), -8.086759e-01);
  EXPECT_DOUBLE_EQ(T->translation().z(), -7.997231e-01);
  for (std::size_t i = 1; i < fixes.size(); ++i) EXPECT_GT(fixes[i].timestamp_s, fixes[i - 1].timestamp_s);
}

// A KITTI layout names the HDL-64E, and a real KITTI scan fits that preset with a margin (the check
// that stops a run on a sensor that does not fit must not fire on the data it was made for).
TEST(KittiRaw, Drive0048NamesTheHdl64AndFitsIt) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = openSource(drive);
  ASSERT_TRUE(src->sensorHint().has_value());
  EXPECT_EQ(src->sensorHint()->preset, "kitti_hdl64");
  const SensorGeometry hdl = SensorGeometry::preset("kitti_hdl64");
  const Scan s = src->read(0);
  const SensorFit fit = measureSensorFit(s.points, hdl);
  RecordProperty("rows", std::to_string(fit.rows_hit) + "/" + std::to_string(fit.rows_spanned));
  RecordProperty("in_fov", std::to_string(fit.in_fov) + "/" + std::to_string(fit.in_range));
  EXPECT_FALSE(sensorMisfit(fit, hdl).has_value());
  EXPECT_GT(fit.rows_hit * 4, fit.rows_spanned * 3);  // > 75 %: far from the 50 % limit
  EXPECT_GT(fit.in_fov * 10, fit.in_range * 9);
}

TEST(KittiRaw, Drive0052WithoutOxtsIsValid) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0052_sync");
  const auto src = openSource(drive);
  EXPECT_EQ(src->size(), 78u);
  EXPECT_TRUE(src->groundTruth().empty());
  EXPECT_TRUE(src->gnss().empty());
  EXPECT_GT(src->read(77).points.size(), 50000u);
}

TEST(KittiOdometry, SequenceWithPosesInTheVelodyneFrame) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto raw = openSource(drive);
  const fs::path seq = makeOdometrySequence(drive, *raw, raw->size());
  const auto odo = openSource(seq.string());
  ASSERT_EQ(odo->size(), raw->size());
  EXPECT_DOUBLE_EQ(odo->timestamp(0), 0.0);
  EXPECT_NEAR(odo->timestamp(21), raw->timestamp(21) - raw->timestamp(0), 1e-9);
  const Scan a = odo->read(4), b = raw->read(4);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Point)), 0);
  const auto gt = odo->groundTruth();
  ASSERT_EQ(gt.size(), 1u);
  const Trajectory ref = raw->groundTruth()[0].poses;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_TRUE(gt[0].poses[i].T_world_sensor.isApprox(ref[i].T_world_sensor, 1e-9)) << i;
  }
}

TEST(KittiOdometry, BadInputNamesTheFile) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto raw = openSource(drive);
  fs::path seq = makeOdometrySequence(drive, *raw, raw->size() - 1);  // one pose line short
  expectInputError([&] { openSource(seq.string()); }, "poses/07.txt", "21 poses for 22 scans");

  seq = makeOdometrySequence(drive, *raw, raw->size());
  std::ofstream(seq / "times.txt", std::ios::app) << "9.9\n";
  expectInputError([&] { openSource(seq.string()); }, "times.txt", "23 timestamps for 22 scans");

  seq = makeOdometrySequence(drive, *raw, raw->size());
  fs::remove(seq / "calib.txt");
  expectInputError([&] { openSource(seq.string()); }, "calib.txt", "missing calibration file");

  seq = makeOdometrySequence(drive, *raw, raw->size());
  std::ofstream(seq / "calib.txt") << "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  expectInputError([&] { openSource(seq.string()); }, "calib.txt", "no 'Tr:' line");

  seq = makeOdometrySequence(drive, *raw, raw->size());
  {
    std::ofstream t(seq / "times.txt");
    for (int i = 0; i < 22; ++i) t << (i == 5 ? 0.0 : 0.1 * i) << "\n";
  }
  expectInputError([&] { openSource(seq.string()); }, "times.txt", "backwards");
}

TEST(KittiOdometry, BadScansNameFileAndFrame) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto raw = openSource(drive);
  const fs::path seq = makeOdometrySequence(drive, *raw, raw->size());
  auto replace = [&](const char* name, const std::string& bytes) {
    fs::remove(seq / "velodyne" / name);
    std::ofstream(seq / "velodyne" / name, std::ios::binary) << bytes;
  };
  replace("000002.bin", std::string(20, '\0'));  // truncated
  const float nan_point[4] = {NAN, 1.0f, 2.0f, 0.0f};
  replace("000003.bin", std::string(reinterpret_cast<const char*>(nan_point), 16));
  replace("000004.bin", "");  // empty
  const auto odo = openSource(seq.string());
  expectInputError([&] { odo->read(2); }, "000002.bin", "(frame 2): size 20 bytes is not a multiple of 16");
  expectInputError([&] { odo->read(3); }, "000003.bin", "(frame 3): point 0 has a NaN");
  expectInputError([&] { odo->read(4); }, "000004.bin", "(frame 4): empty scan");
  EXPECT_NO_THROW(odo->read(5));

  // The prefetcher delivers the errors in order and goes on after each.
  Prefetcher pre(*odo, 3, 0, 7);
  std::vector<std::size_t> ok, bad;
  for (;;) {
    try {
      auto item = pre.next();
      if (!item) break;
      ok.push_back(item->index);
    } catch (const InputError& e) {
      bad.push_back(static_cast<std::size_t>(e.frame()));
    }
  }
  EXPECT_EQ(ok, (std::vector<std::size_t>{0, 1, 5, 6}));
  EXPECT_EQ(bad, (std::vector<std::size_t>{2, 3, 4}));
}

TEST(Sources, UnknownPathsAndLayouts) {
  expectInputError([] { openSource("/nonexistent/drive"); }, "/nonexistent/drive", "no such file");
  const fs::path d = freshDir("unknown_layout");
  expectInputError([&] { openSource(d.string()); }, "unknown_layout", "not a known dataset layout");
  std::ofstream(d / "scan.pcd") << "x";
  expectInputError([&] { openSource((d / "scan.pcd").string()); }, "scan.pcd", "unknown file type");
  // A raw drive whose date directory lacks the calibration files.
  const fs::path drive = freshDir("2011_01_01") / "2011_01_01_drive_0001_sync";
  fs::create_directories(drive / "velodyne_points" / "data");
  std::ofstream(drive / "velodyne_points" / "data" / "0000000000.bin", std::ios::binary)
      << std::string(16, '\0');
  std::ofstream(drive / "velodyne_points" / "timestamps.txt") << "2011-01-01 00:00:00.000000000\n";
  expectInputError([&] { openSource(drive.string()); }, "calib_velo_to_cam.txt", "missing calibration file");
}

TEST(KittiRaw, VerticalCorrectionRaisesElevationKeepsRange) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  SourceOptions as_recorded;
  as_recorded.kitti_vertical_correction = false;
  const Scan plain = openSource(drive, as_recorded)->read(0),
             corrected = openSource(drive)->read(0);       // the default
  EXPECT_TRUE(SourceOptions{}.kitti_vertical_correction);  // decision 116
  ASSERT_EQ(plain.points.size(), corrected.points.size());
  for (std::size_t i = 0; i < plain.points.size(); i += 97) {
    const Point& a = plain.points[i];
    const Point& b = corrected.points[i];
    const double ra = std::sqrt(double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z);
    const double rb = std::sqrt(double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z);
    ASSERT_NEAR(ra, rb, 1e-4 * ra + 1e-5);
    const double ea = std::asin(a.z / ra), eb = std::asin(b.z / rb);
    ASSERT_NEAR((eb - ea) * 180.0 / M_PI, 0.205, 2e-3) << i;
    ASSERT_NEAR(std::atan2(a.y, a.x), std::atan2(b.y, b.x), 1e-5);  // azimuth unchanged
  }
}

namespace {
// Counts how far ahead of the consumer the prefetcher reads.
class CountingSource : public ScanSource {
 public:
  explicit CountingSource(std::size_t n) : n_(n) {}
  std::size_t size() const override { return n_; }
  Scan read(std::size_t i) const override {
    reads_.fetch_add(1);
    Scan s;
    s.timestamp_s = static_cast<double>(i);
    s.points.push_back({static_cast<float>(i), 0, 0, 0});
    return s;
  }
  double timestamp(std::size_t i) const override { return static_cast<double>(i); }
  std::string sensorLabel() const override { return "counting"; }
  std::string describe() const override { return "counting"; }
  mutable std::atomic<std::size_t> reads_{0};

 private:
  std::size_t n_;
};
}  // namespace

TEST(Prefetcher, DeliversInOrderAndReadsAtMostDepthAhead) {
  CountingSource src(1000);
  Prefetcher pre(src, 4);
  std::size_t expected = 0;
  while (auto item = pre.next()) {
    ASSERT_EQ(item->index, expected);
    ASSERT_EQ(item->scan.points[0].x, static_cast<float>(expected));
    // queue (<= 4) + the one being read: never more than 5 ahead of what we consumed.
    ASSERT_LE(src.reads_.load(), expected + 1 + 5);
    ++expected;
  }
  EXPECT_EQ(expected, 1000u);
}

TEST(Prefetcher, StopsEarlyWithoutReadingEverything) {
  CountingSource src(100000);
  {
    Prefetcher pre(src, 2, 10, 0);
    EXPECT_EQ(pre.next()->index, 10u);
  }
  EXPECT_LT(src.reads_.load(), 10u);
}

}  // namespace suma::io
