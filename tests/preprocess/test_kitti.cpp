// Paper step 2 on real KITTI HDL-64E scans: the GPU passes against the CPU reference.
#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "test_data.hpp"

namespace suma::preprocess {

namespace {

using test::GpuTest;

// Tolerances. Points of a real scan fall anywhere in a pixel, and the GPU's atan/asin may round
// differently from libm: a point within an ulp of a pixel border can land in the neighbour (platform
// notes: 281 of 2M points). That can change the winner of a pixel; we allow 0.1 % of valid pixels.
// Where the winner is the same the vertex is a copy of the input point (exact), and the normal's
// inputs are identical, so only float rounding of cross/normalize differs (< 0.1 deg).
constexpr double kMinIndexAgreement = 0.999;
constexpr float kMaxNormalAngleDeg = 0.1f;

void checkDrive(gpu::Context& ctx, const std::string& drive_dir, std::size_t max_scans) {
  const auto files = io::listKittiBins(drive_dir + "/velodyne_points/data");
  ASSERT_FALSE(files.empty());
  const SensorGeometry g = SensorGeometry::preset("kitti_hdl64");
  Preprocessor pre(ctx, g);
  double worst_agreement = 1.0;
  for (std::size_t i = 0; i < files.size() && i < max_scans; ++i) {
    const Scan scan = io::readKittiBin(files[i], static_cast<std::int64_t>(i));
    ASSERT_GT(scan.points.size(), 100000u) << files[i];
    pre.run(scan);
    const RangeImage gpu = pre.download();
    const ImageAgreement a = compareImages(gpu, preprocessCpu(scan, g));
    SCOPED_TRACE(files[i] + ": " + a.summary());
    EXPECT_GE(a.indexAgreement(), kMinIndexAgreement);
    EXPECT_LE(a.only_one, a.valid_b / 1000);  // a lone point at a border may move to an empty neighbour
    EXPECT_EQ(a.max_vertex_error_m, 0.0f);
    EXPECT_LT(a.max_range_rel_error, 1e-6f);
    EXPECT_LT(a.max_normal_angle_deg, kMaxNormalAngleDeg);
    EXPECT_GT(a.normals_compared, gpu.vertices.size() * 9 / 10);
    // A real HDL-64E scan fills most of the 900 x 64 image, and most pixels get a normal.
    EXPECT_GT(gpu.validVertices(), gpu.vertices.size() * 6 / 10);
    EXPECT_GT(gpu.validNormals(), gpu.validVertices() * 7 / 10);
    worst_agreement = std::min(worst_agreement, a.indexAgreement());
  }
  ::testing::Test::RecordProperty("worst_index_agreement", std::to_string(worst_agreement));
}

}  // namespace

TEST_F(GpuTest, KittiDrive0048GpuMatchesCpu) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  checkDrive(ctx(), drive, 1000);
}

TEST_F(GpuTest, KittiDrive0052GpuMatchesCpu) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0052_sync");
  checkDrive(ctx(), drive, 12);
}

TEST_F(GpuTest, RepeatedRunsAreBitIdentical) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto files = io::listKittiBins(drive + "/velodyne_points/data");
  const SensorGeometry g;
  Preprocessor pre(ctx(), g);
  const Scan a = io::readKittiBin(files.at(0), 0), b = io::readKittiBin(files.at(1), 1);
  pre.run(a);
  const RangeImage first = pre.download();
  pre.run(b);  // something else in between
  pre.run(a);
  const RangeImage again = pre.download();
  EXPECT_EQ(first.indices, again.indices);
  EXPECT_EQ(first.vertices, again.vertices);
  EXPECT_EQ(first.normals, again.normals);
}

}  // namespace suma::preprocess
