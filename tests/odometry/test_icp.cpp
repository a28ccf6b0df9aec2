// Paper step 3: the point-to-plane Jacobian, the GPU linearisation against the CPU reference, and
// Gauss-Newton recovering known motions.
#include <random>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/core/se3.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/odometry/icp_cpu.hpp"
#include "suma/odometry/icp_solver.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/analytic_scene.hpp"
#include "test_data.hpp"

namespace suma::odometry {

namespace {

using test::GpuTest;

Eigen::Isometry3d pose(double x, double y, double z, double yaw, double pitch = 0.0, double roll = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return T;
}

double angleOf(const Eigen::Isometry3d& T) { return Eigen::AngleAxisd(T.linear()).angle(); }

}  // namespace

TEST(PointToPlane, AnalyticJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d q0(u(rng), u(rng), u(rng)), m(u(rng), u(rng), u(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    Vector6d J;
    pointToPlane(q0, m, n, &J);
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      Vector6d xi = Vector6d::Zero();
      xi[k] = h;
      const double rp = pointToPlane(se3Exp(xi) * q0, m, n);
      xi[k] = -h;
      const double rm = pointToPlane(se3Exp(xi) * q0, m, n);
      EXPECT_NEAR((rp - rm) / (2 * h), J[k], 1e-6 * (1.0 + std::abs(J[k])))
          << "trial " << trial << " k " << k;
    }
  }
}

TEST_F(GpuTest, GpuLinearisationMatchesCpuOnSyntheticScans) {
  const SensorGeometry g;
  const auto scene = sim::AnalyticScene::courtyard();
  const Scan model_scan = scene.renderPixelCentres(g, pose(0, 0, 1.73, 0), 120.0);
  const Scan data_scan = scene.renderPixelCentres(g, pose(0.8, 0.1, 1.75, 0.02), 120.0);
  preprocess::Preprocessor model(ctx(), g), data(ctx(), g);
  model.run(model_scan);
  data.run(data_scan);
  const OdometryConfig c;
  IcpSolver solver(ctx(), g, c);
  const Eigen::Isometry3d T = pose(0.7, 0.05, 0.0, 0.015);
  const NormalEquations gpu =
      solver.linearize(data.vertexMap(), data.normalMap(), model.vertexMap(), model.normalMap(), T);
  const NormalEquations cpu = linearizeCpu(data.download(), model.download(), g, T, c);
  EXPECT_EQ(gpu.valid, cpu.valid);
  EXPECT_NEAR(gpu.inliers, cpu.inliers, 1e-3 * cpu.inliers);  // border pixels may round differently
  EXPECT_NEAR(gpu.matched, cpu.matched, 1e-3 * cpu.matched);
  EXPECT_GE(cpu.matched, cpu.inliers);
  EXPECT_GT(cpu.inliers, 0.5 * cpu.valid);
  EXPECT_LT((gpu.H - cpu.H).norm(), 2e-3 * cpu.H.norm());
  EXPECT_LT((gpu.g - cpu.g).norm(), 2e-3 * cpu.g.norm() + 1e-3);
}

TEST_F(GpuTest, GaussNewtonRecoversAKnownMotion) {
  const SensorGeometry g;
  const auto scene = sim::AnalyticScene::courtyard();
  const Eigen::Isometry3d A = pose(0, 0, 1.73, 0), B = pose(0.9, -0.2, 1.76, 0.05, 0.01, -0.01);
  preprocess::Preprocessor model(ctx(), g), data(ctx(), g);
  model.run(scene.renderPixelCentres(g, A, 120.0));
  data.run(scene.renderPixelCentres(g, B, 120.0));
  IcpSolver solver(ctx(), g, OdometryConfig{});
  const Eigen::Isometry3d truth = A.inverse() * B;
  const IcpResult r = solver.solve(data.vertexMap(), data.normalMap(), model.vertexMap(), model.normalMap(),
                                   Eigen::Isometry3d::Identity());
  ASSERT_NE(r.status, IcpStatus::Lost);
  const Eigen::Isometry3d err = truth.inverse() * r.T_model_data;
  // Frame-to-frame on exact scans: the remaining error comes from pixel quantisation of the model.
  EXPECT_LT(err.translation().norm(), 0.03) << r.T_model_data.matrix();
  EXPECT_LT(angleOf(err), 0.2 * M_PI / 180.0);
  EXPECT_LE(r.iterations, 10u);
}

TEST_F(GpuTest, RealKittiScansAlignFrameToFrame) {
  SUMA_REQUIRE_KITTI_DRIVE(drive, "2011_09_26_drive_0048_sync");
  const auto src = io::openSource(drive);
  const SensorGeometry g;
  preprocess::Preprocessor model(ctx(), g), data(ctx(), g);
  model.run(src->read(0));
  data.run(src->read(1));
  IcpSolver solver(ctx(), g, OdometryConfig{});
  const IcpResult r = solver.solve(data.vertexMap(), data.normalMap(), model.vertexMap(), model.normalMap(),
                                   Eigen::Isometry3d::Identity());
  const auto gt = src->groundTruth().at(0).poses;
  const Eigen::Isometry3d truth = gt[0].T_world_sensor.inverse() * gt[1].T_world_sensor;
  const Eigen::Isometry3d err = truth.inverse() * r.T_model_data;
  EXPECT_NE(r.status, IcpStatus::Lost);
  EXPECT_LT(err.translation().norm(), 0.1) << "estimate " << r.T_model_data.translation().transpose()
                                           << " truth " << truth.translation().transpose();
  EXPECT_LT(angleOf(err), 0.3 * M_PI / 180.0);
  // CPU reference at the solution.
  const NormalEquations cpu =
      linearizeCpu(data.download(), model.download(), g, r.T_model_data, OdometryConfig{});
  const NormalEquations gpu = solver.linearize(data.vertexMap(), data.normalMap(), model.vertexMap(),
                                               model.normalMap(), r.T_model_data);
  EXPECT_NEAR(gpu.inliers, cpu.inliers, 2e-3 * cpu.inliers);
  EXPECT_LT((gpu.H - cpu.H).norm(), 5e-3 * cpu.H.norm());
}

}  // namespace suma::odometry
