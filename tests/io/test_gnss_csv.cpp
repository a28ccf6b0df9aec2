// GNSS fixes as CSV (the simulator's gnss.csv, a run's gnss_fixes.csv): round trip, empty fields,
// errors naming the file and line.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "suma/core/errors.hpp"
#include "suma/io/gnss_csv.hpp"

namespace suma::io {
namespace {

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::path(testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(GnssCsv, RoundTripsEveryFieldAndTheLeverArm) {
  GnssFix f;
  f.timestamp_s = 1317046450.123456789;
  f.latitude_deg = 49.030860615858;
  f.longitude_deg = 8.3397493123379;
  f.altitude_m = 114.53007507324;
  f.horizontal_accuracy_m = 0.117;
  f.quality = gnss_quality::kRtkFloat;
  f.hdop = 0.9;
  f.num_satellites = 7;
  f.fix_mode = 5;
  f.roll_rad = 0.050175;
  f.pitch_rad = 0.003312;
  GnssFix empty;  // nothing reported but the time
  empty.latitude_deg = empty.longitude_deg = empty.altitude_m = NAN;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-0.8086759, 0.3195559, -0.7997231);
  T.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::string path = (std::filesystem::path(testing::TempDir()) / "fixes.csv").string();
  writeGnssCsv(path, {f, empty}, T);
  const GnssCsv r = readGnssCsv(path);
  ASSERT_EQ(r.fixes.size(), 2u);
  EXPECT_EQ(r.fixes[0].timestamp_s, f.timestamp_s);
  EXPECT_EQ(r.fixes[0].latitude_deg, f.latitude_deg);
  EXPECT_EQ(r.fixes[0].longitude_deg, f.longitude_deg);
  EXPECT_EQ(r.fixes[0].altitude_m, f.altitude_m);
  EXPECT_EQ(r.fixes[0].horizontal_accuracy_m, f.horizontal_accuracy_m);
  EXPECT_TRUE(std::isnan(r.fixes[0].vertical_accuracy_m));
  EXPECT_EQ(r.fixes[0].quality, 5);
  EXPECT_EQ(r.fixes[0].hdop, 0.9);
  EXPECT_EQ(r.fixes[0].num_satellites, 7);
  EXPECT_EQ(r.fixes[0].fix_mode, 5);
  EXPECT_EQ(r.fixes[0].roll_rad, f.roll_rad);
  EXPECT_EQ(r.fixes[0].pitch_rad, f.pitch_rad);
  EXPECT_TRUE(std::isnan(r.fixes[1].latitude_deg));
  EXPECT_EQ(r.fixes[1].quality, gnss_quality::kUnknown);
  ASSERT_TRUE(r.T_sensor_gnss);
  EXPECT_LT((r.T_sensor_gnss->matrix() - T.matrix()).norm(), 1e-15);
}

TEST(GnssCsv, ReadsTheSimulatorsColumnsWithoutTheOptionalOnes) {
  const GnssCsv r = readGnssCsv(writeText("sim.csv",
                                          "time_s,lat_deg,lon_deg,alt_m,horizontal_accuracy_m\n"
                                          "0.100000,49.000000001,8.400000002,110.000,1.044\n"));
  ASSERT_EQ(r.fixes.size(), 1u);
  EXPECT_EQ(r.fixes[0].latitude_deg, 49.000000001);
  EXPECT_EQ(r.fixes[0].horizontal_accuracy_m, 1.044);
  EXPECT_FALSE(r.T_sensor_gnss);
}

TEST(GnssCsv, ErrorsNameTheFileAndLine) {
  try {
    readGnssCsv(writeText("bad.csv", "time_s,lat_deg,lon_deg,alt_m\n1,49,8.4,110\n2,49,8.x,110\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.frame(), 3);
    EXPECT_NE(std::string(e.what()).find("column lon_deg: '8.x' is not a number"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos);
  }
  EXPECT_THROW(readGnssCsv(writeText("nocol.csv", "time_s,lat_deg,alt_m\n1,49,110\n")), InputError);
  EXPECT_THROW(readGnssCsv(writeText("short.csv", "time_s,lat_deg,lon_deg,alt_m\n1,49,8\n")), InputError);
  EXPECT_THROW(readGnssCsv(writeText("empty.csv", "")), InputError);
  EXPECT_THROW(readGnssCsv("/nonexistent/gnss.csv"), InputError);
}

}  // namespace
}  // namespace suma::io
