// Paper step 2 on hand-made scans: depth test, ties, range and field-of-view limits, wrap-around.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::preprocess {

namespace {

using test::GpuTest;

Point along(const Eigen::Vector3d& dir, double range, float intensity = 0.0f) {
  const Eigen::Vector3d p = dir.normalized() * range;
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), intensity};
}

// Runs both implementations; expects them to agree on every pixel and returns the GPU image.
RangeImage runBoth(gpu::Context& ctx, const Scan& scan, const SensorGeometry& g) {
  Preprocessor pre(ctx, g, 1024);
  pre.run(scan);
  RangeImage gpu = pre.download();
  const RangeImage cpu = preprocessCpu(scan, g);
  EXPECT_EQ(gpu.indices, cpu.indices);
  return gpu;
}

std::size_t validCount(const RangeImage& img) { return img.validVertices(); }

}  // namespace

TEST_F(GpuTest, EmptyScanGivesEmptyMaps) {
  const RangeImage img = runBoth(ctx(), Scan{}, SensorGeometry{});
  EXPECT_EQ(validCount(img), 0u);
  EXPECT_EQ(img.validNormals(), 0u);
}

TEST_F(GpuTest, NearestPointWinsItsPixel) {
  const SensorGeometry g;
  const Eigen::Vector3d dir = sim::pixelCentreRay(g, 100, 20);
  Scan scan;
  scan.points = {along(dir, 20.0, 1), along(dir, 10.0, 2), along(dir, 5.0, 3), along(dir, 30.0, 4)};
  const RangeImage img = runBoth(ctx(), scan, g);
  EXPECT_EQ(validCount(img), 1u);
  EXPECT_EQ(img.indices[img.pixel(100, 20)], 2u);
  EXPECT_NEAR(img.vertices[img.pixel(100, 20)].w(), 5.0f, 1e-5f);
}

TEST_F(GpuTest, TiesGoToTheLowerIndex) {
  const SensorGeometry g;
  const Point p = along(sim::pixelCentreRay(g, 450, 40), 12.0);
  Scan scan;
  scan.points = {along(sim::pixelCentreRay(g, 10, 10), 8.0), p, p, p};
  const RangeImage img = runBoth(ctx(), scan, g);
  EXPECT_EQ(img.indices[img.pixel(450, 40)], 1u);
}

TEST_F(GpuTest, RangeAndFieldOfViewLimitsDropPoints) {
  const SensorGeometry g;  // 2 .. 75 m, +3.205 .. -24.795 deg
  Scan scan;
  scan.points = {
      along(sim::pixelCentreRay(g, 300, 30), 1.5),                           // closer than min_range_m
      along(sim::pixelCentreRay(g, 301, 30), 80.0),                          // farther than max_range_m
      along(Eigen::Vector3d(1.0, 0.0, std::tan(10.0 * M_PI / 180)), 20.0),   // above +3.205 deg
      along(Eigen::Vector3d(1.0, 0.0, -std::tan(30.0 * M_PI / 180)), 20.0),  // below -24.795 deg
      along(sim::pixelCentreRay(g, 302, 30), 74.9),                          // inside: kept
  };
  const RangeImage img = runBoth(ctx(), scan, g);
  EXPECT_EQ(validCount(img), 1u);
  EXPECT_EQ(img.indices[img.pixel(302, 30)], 4u);
}

TEST_F(GpuTest, ColumnsRunClockwiseFromBehind) {
  const SensorGeometry g;
  Scan scan;
  scan.points = {along({1, 0, 0}, 10.0),    // straight ahead: image centre
                 along({0, 1, 0}, 10.0),    // left (+y): first quarter
                 along({0, -1, 0}, 10.0)};  // right (-y): third quarter
  const RangeImage img = runBoth(ctx(), scan, g);
  auto column = [&](std::uint32_t idx) {
    for (std::size_t pix = 0; pix < img.indices.size(); ++pix) {
      if (img.indices[pix] == idx) return static_cast<int>(pix % g.width);
    }
    return -1;
  };
  EXPECT_EQ(column(0), 450);
  EXPECT_EQ(column(1), 225);
  EXPECT_EQ(column(2), 675);
}

TEST_F(GpuTest, NormalsWrapAroundTheImageEdges) {
  // A wall behind the sensor (x = -10) is seen at both image edges; the last column's right
  // neighbour is column 0 and column 0's left neighbour the last column.
  const SensorGeometry g;
  sim::AnalyticScene wall;
  wall.add(sim::Plane{Eigen::Vector3d::UnitX(), -10.0});
  const Scan scan = wall.renderPixelCentres(g, Eigen::Isometry3d::Identity(), 100.0);
  const RangeImage img = runBoth(ctx(), scan, g);
  for (const int u : {0, g.width - 1}) {
    const Eigen::Vector4f n = img.normals[img.pixel(u, 10)];
    ASSERT_EQ(n.w(), 1.0f) << "column " << u;
    EXPECT_NEAR(n.x(), 1.0f, 1e-4f) << "column " << u;  // facing the sensor at the origin
  }
}

TEST_F(GpuTest, IsolatedPointHasNoNormal) {
  const SensorGeometry g;
  Scan scan;
  scan.points = {along(sim::pixelCentreRay(g, 200, 10), 10.0)};
  const RangeImage img = runBoth(ctx(), scan, g);
  EXPECT_EQ(validCount(img), 1u);
  EXPECT_EQ(img.validNormals(), 0u);
}

TEST_F(GpuTest, PointBufferGrowsForLargeScans) {
  // 4 x 150k points: more than the initial capacity (1024 in runBoth), same answer as the CPU.
  const SensorGeometry g;
  Scan scan;
  for (std::int64_t i = 0; i < 600000; ++i) {
    const double a = static_cast<double>(i) * 2.399963;  // golden angle: spread over all azimuths
    const double el = (-24.0 + 26.0 * static_cast<double>((i * 7919) % 600000) / 600000.0) * M_PI / 180.0;
    scan.points.push_back(
        along({std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el)}, 3.0 + (i % 500) * 0.1));
  }
  Preprocessor pre(ctx(), g, 1024);
  pre.run(scan);
  const RangeImage gpu = pre.download();
  const RangeImage cpu = preprocessCpu(scan, g);
  std::size_t same = 0;
  for (std::size_t i = 0; i < gpu.indices.size(); ++i) same += gpu.indices[i] == cpu.indices[i];
  EXPECT_GT(static_cast<double>(same) / static_cast<double>(gpu.indices.size()), 0.999);
  EXPECT_GT(validCount(gpu), gpu.indices.size() * 9 / 10);
}

}  // namespace suma::preprocess
