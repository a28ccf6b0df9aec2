// MRPT rawlogs: the real VLP-16 and RTK recordings Debian's mrpt-common ships, round trips through
// writeRawlog (synthetic scans, KITTI raw drive 0048) and bad input.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <unistd.h>

#include <gtest/gtest.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/serialization/CArchive.h>

#include "suma/core/errors.hpp"
#include "suma/core/sensor_fit.hpp"
#include "suma/io/rawlog_writer.hpp"
#include "suma/io/scan_source.hpp"
#include "test_data.hpp"

namespace suma::io {

namespace {

namespace fs = std::filesystem;

// One folder per process (ctest runs tests in parallel, and other build trees run the same tests),
// removed when the process ends.
fs::path tmpDir() {
  const fs::path d = fs::temp_directory_path() / "suma_test_rawlog" / std::to_string(getpid());
  fs::create_directories(d);
  return d;
}

class RemoveTmpDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(tmpDir(), ec);
  }
};
[[maybe_unused]] const auto* const kRemoveTmpDir = ::testing::AddGlobalTestEnvironment(new RemoveTmpDir);

std::string tmpFile(const std::string& name) { return (tmpDir() / name).string(); }

/// A file of Debian's mrpt-common (/usr/share/mrpt/datasets), or skip (fail when CI=true).
// NOLINTBEGIN(bugprone-macro-parentheses): `var` is the name of the variable the macro declares
#define SUMA_REQUIRE_MRPT_DATASET(var, name)                               \
  const std::string var = std::string("/usr/share/mrpt/datasets/") + name; \
  if (!fs::exists(var)) {                                                  \
    if (::suma::test::inCi()) {                                            \
      FAIL() << var << " missing: install Debian's mrpt-common";           \
    }                                                                      \
    GTEST_SKIP() << var << " missing: install Debian's mrpt-common";       \
  }
// NOLINTEND(bugprone-macro-parentheses)

/// Serves synthetic scans: awkward float bit patterns, per-source label, optional GNSS fixes.
class SyntheticSource : public ScanSource {
 public:
  SyntheticSource(std::size_t n, std::string label, std::size_t n_gnss, double t0 = 1317040000.123456)
      : n_(n), label_(std::move(label)), t0_(t0) {
    for (std::size_t k = 0; k < n_gnss; ++k) {
      GnssFix f;
      f.timestamp_s = t0_ + 0.05 + 0.1 * static_cast<double>(k);  // between the scans
      f.latitude_deg = 49.011 + 1e-6 * static_cast<double>(k);
      f.longitude_deg = 8.4236 - 3e-7 * static_cast<double>(k);
      f.altitude_m = 112.79 + 0.01 * static_cast<double>(k);
      f.num_satellites = 4 + static_cast<int>(k % 7);
      f.fix_mode = static_cast<int>(k % 6);
      gnss_.push_back(f);
    }
  }
  std::size_t size() const override { return n_; }
  double timestamp(std::size_t i) const override { return t0_ + 0.1 * static_cast<double>(i); }
  std::string sensorLabel() const override { return label_; }
  std::string describe() const override { return "synthetic"; }
  std::vector<GnssFix> gnss() const override { return gnss_; }
  Scan read(std::size_t i) const override {
    Scan s;
    s.timestamp_s = timestamp(i);
    if (i == empty_scan) return s;
    const float specials[] = {-0.0f, 1e-40f, 3.4e38f, -1e-7f, 0.1f, 129.99f};
    for (std::size_t k = 0; k < 500 + 37 * i; ++k) {
      const float a = static_cast<float>(k) * 0.0123f + static_cast<float>(i);
      const float intensity = 0.37f * static_cast<float>(k % 3);
      s.points.push_back({std::cos(a) * (2.0f + a), std::sin(a) * 3.0f, specials[k % 6], intensity});
    }
    if (i == nan_scan) s.points[5].y = NAN;
    return s;
  }
  std::size_t empty_scan = SIZE_MAX, nan_scan = SIZE_MAX;

 private:
  std::size_t n_;
  std::string label_;
  double t0_;
  std::vector<GnssFix> gnss_;
};

void expectSameScans(const ScanSource& a, const ScanSource& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Scan sa = a.read(i), sb = b.read(i);
    ASSERT_EQ(sa.points.size(), sb.points.size()) << "scan " << i;
    EXPECT_EQ(std::memcmp(sa.points.data(), sb.points.data(), sa.points.size() * sizeof(Point)), 0)
        << "scan " << i;
    EXPECT_NEAR(sa.timestamp_s, sb.timestamp_s, 1e-6) << "scan " << i;
    EXPECT_NEAR(a.timestamp(i), b.timestamp(i), 1e-6) << "scan " << i;
  }
}

/// Position, satellites and mode survive GGA; accuracies do not (docs/io-rawlog.md).
void expectSameGnss(const std::vector<GnssFix>& a, const std::vector<GnssFix>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].timestamp_s, b[i].timestamp_s, 1e-6) << i;
    EXPECT_EQ(a[i].latitude_deg, b[i].latitude_deg) << i;
    EXPECT_EQ(a[i].longitude_deg, b[i].longitude_deg) << i;
    EXPECT_EQ(a[i].altitude_m, b[i].altitude_m) << i;
    EXPECT_EQ(a[i].num_satellites, b[i].num_satellites) << i;
    EXPECT_EQ(a[i].fix_mode, b[i].fix_mode) << i;
  }
}

template <typename F>
InputError expectInputError(F&& f, const std::string& file, std::int64_t frame, const std::string& needle) {
  try {
    f();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.frame(), frame) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "expected an InputError containing '" << needle << "'";
  return InputError(file, frame, "");
}

double dot(const Point& a, const Point& b) {
  return double{a.x} * b.x + double{a.y} * b.y + double{a.z} * b.z;
}
double rangeOf(const Point& p) { return std::sqrt(dot(p, p)); }

void expectPlausibleVlp16(const Scan& s) {
  // A VLP-16 revolution has at most 16 returns per firing and at most ~3620 firings (5 Hz, 55.296 us
  // per firing); MRPT's decoding keeps ranges of 1 to 130 m.
  EXPECT_GT(s.points.size(), 5000u);
  EXPECT_LE(s.points.size(), 16u * 3620u);
  ASSERT_EQ(s.time_offset_s.size(), s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const Point& p = s.points[i];
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << i;
    ASSERT_GE(rangeOf(p), 0.99) << i;
    ASSERT_LT(rangeOf(p), 130.0) << i;
    ASSERT_LE(std::abs(std::asin(p.z / rangeOf(p))), 15.2 * M_PI / 180.0) << i;  // beams at -15..15 deg
    ASSERT_GE(p.intensity, 0.0f);
    ASSERT_LE(p.intensity, 1.0f);
    ASSERT_GE(s.time_offset_s[i], 0.0f) << i;
    ASSERT_LT(s.time_offset_s[i], 0.2f) << i;  // one revolution at >= 5 Hz
    if (i > 0) {
      ASSERT_GE(s.time_offset_s[i], s.time_offset_s[i - 1]) << i;  // firing order
    }
  }
  EXPECT_GT(s.timestamp_s, 946684800.0);  // a Unix time after 2000
}

}  // namespace

TEST(RawlogReal, Vlp16VelodyneScanDecodesToOneRevolution) {
  SUMA_REQUIRE_MRPT_DATASET(path, "test_velodyne_VLP16.rawlog");
  const auto src = openSource(path);
  ASSERT_EQ(src->size(), 1u);
  EXPECT_FALSE(src->sensorLabel().empty());
  const Scan s = src->read(0);
  expectPlausibleVlp16(s);
  EXPECT_EQ(s.timestamp_s, src->timestamp(0));
  EXPECT_TRUE(src->gnss().empty());
}

// The recording names its sensor (the packets' model byte 0x22), and its points fit the VLP-16 preset
// but not the HDL-64E default, which made "0 surfels" of it before (issue 18).
TEST(RawlogReal, Vlp16VelodyneScanNamesItsSensorAndFitsOnlyIt) {
  SUMA_REQUIRE_MRPT_DATASET(path, "test_velodyne_VLP16.rawlog");
  const auto src = openSource(path);
  const auto hint = src->sensorHint();
  ASSERT_TRUE(hint.has_value());
  EXPECT_EQ(hint->preset, "vlp16");
  EXPECT_NE(hint->reason.find("model byte 0x22: VLP-16"), std::string::npos) << hint->reason;
  const Scan s = src->read(0);
  const SensorGeometry vlp = SensorGeometry::preset("vlp16"), hdl = SensorGeometry::preset("kitti_hdl64");
  const SensorFit fits = measureSensorFit(s.points, vlp), wrong = measureSensorFit(s.points, hdl);
  RecordProperty("vlp16_rows", std::to_string(fits.rows_hit) + "/" + std::to_string(fits.rows_spanned));
  RecordProperty("hdl64_rows", std::to_string(wrong.rows_hit) + "/" + std::to_string(wrong.rows_spanned));
  EXPECT_FALSE(sensorMisfit(fits, vlp).has_value());
  EXPECT_TRUE(sensorMisfit(wrong, hdl).has_value());
}

// rot_scan_velodyne.rawlog is MRPT's fromVelodyne() of the sweep in test_velodyne_VLP16.rawlog (same
// label and timestamp): our range-image geometry must give the rays of MRPT's own decoding.
TEST(RawlogReal, RotatingScanAgreesWithMrptsDecodingOfTheSameSweep) {
  SUMA_REQUIRE_MRPT_DATASET(velo_path, "test_velodyne_VLP16.rawlog");
  SUMA_REQUIRE_MRPT_DATASET(rot_path, "rot_scan_velodyne.rawlog");
  const auto velo = openSource(velo_path), rot = openSource(rot_path);
  ASSERT_EQ(rot->size(), 1u);
  ASSERT_EQ(rot->sensorLabel(), velo->sensorLabel());
  ASSERT_NEAR(rot->timestamp(0), velo->timestamp(0), 1e-6);
  const Scan r = rot->read(0), v = velo->read(0);
  expectPlausibleVlp16(r);
  ASSERT_EQ(r.points.size(), v.points.size());  // same returns, same (firing, laser) order
  double worst_range = 0.0, worst_angle = 0.0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const Point &a = r.points[i], &b = v.points[i];
    const double cosang = dot(a, b) / (rangeOf(a) * rangeOf(b));
    worst_range = std::max(worst_range, std::abs(rangeOf(a) - rangeOf(b)));
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, cosang)) * 180.0 / M_PI);
    EXPECT_EQ(a.intensity, b.intensity) << i;
  }
  RecordProperty("worst_range_m", std::to_string(worst_range));
  RecordProperty("worst_angle_deg", std::to_string(worst_angle));
  EXPECT_LT(worst_range, 0.005);  // 2 mm range units
  EXPECT_LT(worst_angle, 0.5);    // linear azimuth over the sweep vs per-block azimuths
}

TEST(RawlogReal, RtkPathGivesItsGpsFixesAndIsNoScanSource) {
  SUMA_REQUIRE_MRPT_DATASET(path, "test_rtk_path.rawlog");
  const std::vector<RawlogGnssFix> fixes = readRawlogGnss(path);
  ASSERT_EQ(fixes.size(), 691u);  // every CObservationGPS of the file has a GGA message
  std::map<std::string, const GnssFix*> last;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const GnssFix& f = fixes[i].fix;
    ASSERT_TRUE(std::isfinite(f.latitude_deg) && std::isfinite(f.longitude_deg));
    ASSERT_TRUE(std::isfinite(f.altitude_m));
    ASSERT_LE(std::abs(f.latitude_deg), 90.0);
    ASSERT_LE(std::abs(f.longitude_deg), 180.0);
    ASSERT_GE(f.num_satellites, 4) << i;  // a 3D fix needs four
    ASSERT_GE(f.fix_mode, 1) << i;        // GGA quality: a valid fix
    if (i > 0) {
      ASSERT_GE(f.timestamp_s, fixes[i - 1].fix.timestamp_s) << i;
    }
    // Consecutive fixes of one antenna lie close together: a vehicle, not jumps.
    if (const GnssFix* prev = last[fixes[i].sensor_label]) {
      const double dn = (f.latitude_deg - prev->latitude_deg) * 111.2e3;
      const double de =
          (f.longitude_deg - prev->longitude_deg) * 111.2e3 * std::cos(f.latitude_deg * M_PI / 180.0);
      ASSERT_LT(std::hypot(dn, de), 50.0) << i;
    }
    last[fixes[i].sensor_label] = &f;
  }
  EXPECT_EQ(last.size(), 3u);  // three receivers
  expectInputError([&] { openSource(path); }, path, InputError::kNoFrame, "CObservationGPS x691");
}

TEST(RawlogReal, SensoryFrameFormIsTraversed) {
  SUMA_REQUIRE_MRPT_DATASET(path, "kf-slam_6D_demo.rawlog");  // actions + sensory frames, no LiDAR
  expectInputError([&] { openSource(path); }, path, InputError::kNoFrame, "CObservationBearingRange x600");
}

TEST(RawlogRoundTrip, SyntheticScansAreBitIdenticalInEveryForm) {
  const SyntheticSource src(7, "velo_top", 5);
  for (const int level : {1, 9, 0}) {
    for (const bool frames : {false, true}) {
      RawlogWriteOptions opts;
      opts.compression_level = level;
      opts.sensory_frames = frames;
      const std::string path =
          tmpFile("synthetic_" + std::to_string(level) + (frames ? "_sf" : "") + ".rawlog");
      std::vector<std::size_t> progress;
      writeRawlog(src, path, opts, [&](std::size_t done, std::size_t total) {
        EXPECT_EQ(total, 7u);
        progress.push_back(done);
      });
      EXPECT_EQ(progress, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 7}));
      EXPECT_FALSE(fs::exists(path + ".partial"));
      const auto back = openSource(path);
      EXPECT_EQ(back->sensorLabel(), "velo_top");
      expectSameScans(src, *back);
      expectSameGnss(src.gnss(), back->gnss());
      for (const GnssFix& f : back->gnss()) EXPECT_TRUE(std::isnan(f.horizontal_accuracy_m));
      EXPECT_TRUE(back->read(0).time_offset_s.empty());
      const auto labelled = readRawlogGnss(path);
      ASSERT_EQ(labelled.size(), 5u);
      EXPECT_EQ(labelled[0].sensor_label, "gnss");
    }
  }
}

// The actions-observations form of MRPT's own tools: a CActionCollection before each sensory frame.
// suma passes over the collections' bytes without MRPT's readers (decision 105): every scan must
// still come back bit-identical, after collections of odometry actions (a pose PDF rebuilt from the
// increment), of a 2D action that stores its PDF as a nested object, of a 3D action, and empty ones.
TEST(RawlogRoundTrip, ActionsBetweenSensoryFramesArePassedOver) {
  const SyntheticSource src(6, "velo_top", 3);
  RawlogWriteOptions opts;
  opts.sensory_frames = true;
  opts.compression_level = 0;
  const std::string frames = tmpFile("frames_only.rawlog");
  writeRawlog(src, frames, opts);
  for (const int level : {0, 6}) {
    const std::string path = tmpFile("with_actions_" + std::to_string(level) + ".rawlog");
    {
      mrpt::io::CFileGZInputStream in(frames);
      auto from = mrpt::serialization::archiveFrom(in);
      mrpt::io::CFileGZOutputStream out;
      ASSERT_TRUE(out.open(path, level));
      auto to = mrpt::serialization::archiveFrom(out);
      for (int k = 0;; ++k) {
        mrpt::serialization::CSerializable::Ptr obj;
        try {
          obj = from.ReadObject();
        } catch (const mrpt::serialization::CExceptionEOF&) {
          break;
        }
        mrpt::obs::CActionCollection actions;
        if (k % 4 != 3) {
          mrpt::obs::CActionRobotMovement2D odometry;
          odometry.computeFromOdometry(mrpt::poses::CPose2D(0.5 * k, 0.1, 0.01 * k), {});
          actions.insert(odometry);
        }
        if (k % 2 == 1) {
          mrpt::obs::CActionRobotMovement2D matched;  // its PDF stored as an object inside it
          matched.estimationMethod = mrpt::obs::CActionRobotMovement2D::emScan2DMatching;
          matched.poseChange = mrpt::poses::CPosePDF::Ptr(
              std::make_shared<mrpt::poses::CPosePDFGaussian>(mrpt::poses::CPose2D(1.0, 2.0, 0.3)));
          actions.insert(matched);
          mrpt::obs::CActionRobotMovement3D motion;
          actions.insert(motion);
        }
        to << actions << *obj;
      }
    }
    const auto back = openSource(path);
    EXPECT_EQ(back->sensorLabel(), "velo_top");
    expectSameScans(src, *back);
    expectSameGnss(src.gnss(), back->gnss());
  }
}

TEST(RawlogRoundTrip, RandomAccessRereadsFromTheStart) {
  const SyntheticSource src(9, "v", 3);
  const std::string path = tmpFile("random_access.rawlog");
  writeRawlog(src, path);
  const auto back = openSource(path);
  for (const std::size_t i : {5u, 2u, 8u, 8u, 0u, 3u}) {
    const Scan a = src.read(i), b = back->read(i);
    ASSERT_EQ(a.points.size(), b.points.size()) << i;
    EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Point)), 0) << i;
  }
  expectInputError([&] { back->read(9); }, path, 9, "has 9 scans");
}

TEST(RawlogRoundTrip, KittiRawDrive0048IsBitIdentical) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto kitti = openSource(drive);
  const std::string path = tmpFile("drive_0048.rawlog");
  writeRawlog(*kitti, path);
  const auto back = openSource(path);
  EXPECT_EQ(back->sensorLabel(), kitti->sensorLabel());
  expectSameScans(*kitti, *back);
  expectSameGnss(kitti->gnss(), back->gnss());
}

TEST(RawlogBadInput, TruncatedGzipAtAnyLength) {
  const std::string good = tmpFile("to_truncate.rawlog"), bad = tmpFile("truncated.rawlog");
  writeRawlog(SyntheticSource(6, "v", 4), good);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const double fraction : {0.5, 0.1, 0.9, 0.999}) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(static_cast<double>(bytes.size()) * fraction));
    expectInputError([&] { openSource(bad); }, bad, InputError::kNoFrame, "truncated or corrupt");
  }
}

TEST(RawlogBadInput, CorruptBytes) {
  const std::string good = tmpFile("to_corrupt.rawlog"), bad = tmpFile("corrupt.rawlog");
  writeRawlog(SyntheticSource(6, "v", 4), good);
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const double at : {0.3, 0.6, 0.97}) {
    std::string broken = bytes;
    const auto k = static_cast<std::size_t>(static_cast<double>(bytes.size()) * at);
    for (std::size_t j = k; j < k + 4; ++j) broken[j] = static_cast<char>(broken[j] ^ 0x5A);
    std::ofstream(bad, std::ios::binary | std::ios::trunc)
        .write(broken.data(), static_cast<std::streamsize>(broken.size()));
    expectInputError([&] { openSource(bad); }, bad, InputError::kNoFrame, "truncated or corrupt");
  }
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << "not a rawlog at all";
  EXPECT_THROW(openSource(bad), InputError);
}

TEST(RawlogBadInput, TruncatedPlainRawlog) {
  const std::string good = tmpFile("plain_to_truncate.rawlog"), bad = tmpFile("plain_truncated.rawlog");
  RawlogWriteOptions plain;
  plain.compression_level = 0;
  writeRawlog(SyntheticSource(3, "v", 0), good, plain);
  fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
  fs::resize_file(bad, fs::file_size(good) - 100);
  expectInputError([&] { openSource(bad); }, bad, InputError::kNoFrame, "truncated or corrupt");
}

TEST(RawlogBadInput, NoLidarObservations) {
  const std::string path = tmpFile("gnss_only.rawlog");
  writeRawlog(SyntheticSource(0, "v", 3), path);
  expectInputError([&] { openSource(path); }, path, InputError::kNoFrame, "no LiDAR observations");
  EXPECT_EQ(readRawlogGnss(path).size(), 3u);
}

TEST(RawlogBadInput, EmptyAndNonFiniteScansNameTheirFrame) {
  SyntheticSource src(5, "v", 0);
  src.empty_scan = 2;
  src.nan_scan = 3;
  const std::string path = tmpFile("bad_scans.rawlog");
  writeRawlog(src, path);
  const auto back = openSource(path);
  EXPECT_EQ(back->read(1).points.size(), src.read(1).points.size());
  expectInputError([&] { back->read(2); }, path, 2, "no points");
  expectInputError([&] { back->read(3); }, path, 3, "point 5 has a NaN");
  EXPECT_EQ(back->read(4).points.size(), src.read(4).points.size());
}

// Two plain rawlogs joined are one rawlog with two LiDARs.
class TwoLidars : public ::testing::Test {
 protected:
  void SetUp() override {
    RawlogWriteOptions plain;
    plain.compression_level = 0;
    const std::string a = tmpFile("front.rawlog"), b = tmpFile("rear.rawlog");
    writeRawlog(SyntheticSource(3, "front", 0), a, plain);
    writeRawlog(rear, b, plain);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << std::ifstream(a, std::ios::binary).rdbuf() << std::ifstream(b, std::ios::binary).rdbuf();
  }
  SyntheticSource rear{4, "rear", 0, 1317040100.5};
  std::string path = tmpFile("two_lidars.rawlog");
};

TEST_F(TwoLidars, NoLabelChosenListsTheLabels) {
  const InputError e =
      expectInputError([&] { openSource(path); }, path, InputError::kNoFrame, "several LiDARs");
  EXPECT_NE(std::string(e.what()).find("'front' (3 scans), 'rear' (4 scans)"), std::string::npos) << e.what();
}

TEST_F(TwoLidars, UnknownLabelListsTheLabels) {
  SourceOptions opts;
  opts.sensor_label = "left";
  const InputError e =
      expectInputError([&] { openSource(path, opts); }, path, InputError::kNoFrame, "'left'");
  EXPECT_NE(std::string(e.what()).find("'front' (3 scans), 'rear' (4 scans)"), std::string::npos) << e.what();
}

TEST_F(TwoLidars, ChosenLabelGivesItsScans) {
  SourceOptions opts;
  opts.sensor_label = "rear";
  const auto src = openSource(path, opts);
  EXPECT_EQ(src->sensorLabel(), "rear");
  expectSameScans(rear, *src);
}

// A source that fails at scan 2: the writer passes its InputError on and leaves no file behind.
class FailingSource : public SyntheticSource {
 public:
  FailingSource() : SyntheticSource(5, "v", 0) {}
  Scan read(std::size_t i) const override {
    if (i == 2) throw InputError("scan_2.bin", 2, "broken");
    return SyntheticSource::read(i);
  }
};

TEST(RawlogWriter, FailureLeavesNoFile) {
  const std::string path = tmpFile("failed.rawlog");
  fs::remove(path);
  expectInputError([&] { writeRawlog(FailingSource(), path); }, "scan_2.bin", 2, "broken");
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_THROW(writeRawlog(SyntheticSource(1, "v", 0), tmpFile("no_such_dir/x.rawlog")), Error);
  EXPECT_FALSE(fs::exists(tmpFile("no_such_dir")));
}

TEST(RawlogBadInput, MissingFile) {
  EXPECT_THROW(openSource(tmpFile("does_not_exist.rawlog")), InputError);
  EXPECT_THROW(readRawlogGnss(tmpFile("does_not_exist.rawlog")), InputError);
}

}  // namespace suma::io
