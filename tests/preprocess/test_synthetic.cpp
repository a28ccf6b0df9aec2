// Paper step 2 on scans of known geometry: GPU vs CPU reference, and both vs the true surfaces.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::preprocess {

namespace {

constexpr double kSensorHeight = 1.73;

Eigen::Isometry3d sensorPose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.3, -0.2, kSensorHeight);
  T.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  return T;
}

class SyntheticTest : public test::GpuTest, public ::testing::WithParamInterface<std::string> {};

}  // namespace

TEST_P(SyntheticTest, GpuMatchesCpuReference) {
  const SensorGeometry g = SensorGeometry::preset(GetParam());
  const Scan scan = sim::AnalyticScene::courtyard().renderPixelCentres(g, sensorPose(), 120.0);
  ASSERT_GT(scan.points.size(), static_cast<std::size_t>(g.width * g.height / 2));
  Preprocessor pre(ctx(), g);
  pre.run(scan);
  const RangeImage gpu = pre.download();
  const RangeImage cpu = preprocessCpu(scan, g);
  const ImageAgreement a = compareImages(gpu, cpu);
  // One ray per pixel centre: no point is near a pixel border, so GPU and CPU must agree exactly on
  // which point wins; vertices are copies of the input; normals differ only by float rounding.
  EXPECT_EQ(a.same_index, scan.points.size()) << a.summary();
  EXPECT_EQ(a.indexAgreement(), 1.0) << a.summary();
  EXPECT_EQ(a.max_vertex_error_m, 0.0f) << a.summary();
  EXPECT_LT(a.max_range_rel_error, 1e-6f) << a.summary();
  EXPECT_EQ(a.normal_validity_differs, 0u) << a.summary();
  EXPECT_LT(a.max_normal_angle_deg, 0.1f) << a.summary();
}

TEST_P(SyntheticTest, NormalsAreTheTrueSurfaceNormals) {
  const SensorGeometry g = SensorGeometry::preset(GetParam());
  std::vector<Eigen::Vector3f> true_normals;
  const Scan scan = sim::AnalyticScene::courtyard().renderPixelCentres(g, sensorPose(), 120.0, &true_normals);
  Preprocessor pre(ctx(), g);
  pre.run(scan);
  const RangeImage img = pre.download();

  std::size_t planar = 0, checked = 0;
  float worst_deg = 0.0f;
  for (int v = 1; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      // The stencil of normal_map.comp: the pixel above and the left / right neighbours.
      const std::uint32_t c = img.indices[img.pixel(u, v)];
      const std::uint32_t up = img.indices[img.pixel(u, v - 1)];
      const std::uint32_t r = img.indices[img.pixel((u + 1) % g.width, v)];
      const std::uint32_t l = img.indices[img.pixel((u + g.width - 1) % g.width, v)];
      if (c == kInvalidIndex || up == kInvalidIndex || (r == kInvalidIndex && l == kInvalidIndex)) {
        EXPECT_EQ(img.normals[img.pixel(u, v)].w(), 0.0f) << "normal without neighbours at " << u << "," << v;
        continue;
      }
      const Eigen::Vector3f n_true = true_normals[c];
      auto p = [&](std::uint32_t i) {
        return Eigen::Vector3f(scan.points[i].x, scan.points[i].y, scan.points[i].z);
      };
      // The points lie on one plane when they share its normal and offset.
      auto onPlane = [&](std::uint32_t i) {
        return i == kInvalidIndex ||
               (n_true.isApprox(true_normals[i], 1e-5f) && std::abs(n_true.dot(p(i) - p(c))) <= 1e-3f);
      };
      if (!onPlane(up) || !onPlane(r) || !onPlane(l)) continue;
      ++planar;
      const Eigen::Vector4f n = img.normals[img.pixel(u, v)];
      ASSERT_EQ(n.w(), 1.0f) << u << "," << v;
      EXPECT_NEAR(n.head<3>().norm(), 1.0f, 1e-5f);
      const float dot = std::clamp(n.head<3>().dot(n_true), -1.0f, 1.0f);
      worst_deg = std::max(worst_deg, std::acos(dot) * 57.29578f);
      ++checked;
      EXPECT_LT(n.head<3>().dot(p(c)), 0.0f) << "normal must face the sensor at " << u << "," << v;
    }
  }
  EXPECT_GT(planar, static_cast<std::size_t>(0.8 * g.width * (g.height - 1))) << "too few planar pixels";
  // Float cross products of points 0.1 .. 1 m apart: a few hundredths of a degree at most.
  EXPECT_LT(worst_deg, 0.5f) << "over " << checked << " planar pixels";
}

TEST_P(SyntheticTest, GroundPointsKeepTheirHeight) {
  const SensorGeometry g = SensorGeometry::preset(GetParam());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = kSensorHeight;
  std::vector<Eigen::Vector3f> normals;
  const Scan scan = sim::AnalyticScene::courtyard().renderPixelCentres(g, T, 120.0, &normals);
  Preprocessor pre(ctx(), g);
  pre.run(scan);
  const RangeImage img = pre.download();
  std::size_t ground = 0;
  for (std::size_t pix = 0; pix < img.indices.size(); ++pix) {
    const std::uint32_t i = img.indices[pix];
    if (i == kInvalidIndex || normals[i].z() < 0.99f) continue;
    if (img.vertices[pix].z() > -1.0f) continue;  // the van's roof also faces up
    ++ground;
    EXPECT_NEAR(img.vertices[pix].z(), -kSensorHeight, 1e-4);
    EXPECT_NEAR(img.vertices[pix].w(), img.vertices[pix].head<3>().norm(), 1e-4f);
  }
  EXPECT_GT(ground, 0u);
}

INSTANTIATE_TEST_SUITE_P(Sensors, SyntheticTest,
                         ::testing::Values("kitti_hdl64", "vlp16", "vlp32c", "os1_64", "os1_128"));

}  // namespace suma::preprocess
