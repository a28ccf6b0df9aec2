// Paper step 2 with motion compensation (decision 113): a sweep simulated from a moving sensor,
// deskewed by per-point times and by azimuth, GPU against the CPU reference and both against the walls.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/core/errors.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"
#include "suma/sim/lidar_model.hpp"

namespace suma::preprocess {

namespace {

constexpr double kHalf = 20.0;  // the room's inner walls at x, y = +-20 m, floor -2 m, ceiling 10 m

sim::Scene closedRoom() {
  sim::Scene s;
  const Eigen::Vector3d lo(-kHalf - 1, -kHalf - 1, -3), hi(kHalf + 1, kHalf + 1, 11);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d a = lo, b = hi;
      const double inner = axis == 2 ? (side == 0 ? -2.0 : 10.0) : (side == 0 ? -kHalf : kHalf);
      if (side == 0) {
        b[axis] = inner;
      } else {
        a[axis] = inner;
      }
      s.add(sim::SceneBox{a, b, sim::Material::Facade, 0.3f, 1.0f});
    }
  }
  s.build();
  return s;
}

/// Distance of a world point to the nearest inner face of the room.
double offTheWalls(const Eigen::Vector3d& p) {
  return std::min({std::abs(std::abs(p.x()) - kHalf), std::abs(std::abs(p.y()) - kHalf),
                   std::abs(p.z() + 2.0), std::abs(p.z() - 10.0)});
}

struct Moving {
  Eigen::Isometry3d increment;  // the motion over the sweep, in the sensor frame at its start
  Scan scan;                    // as the moving sensor measured it, with per-point times
};

Moving movingSweep() {
  sim::LidarModel m = sim::LidarModel::preset("kitti_hdl64");
  m.elevation_bias_deg = 0.0;  // points where they are: what is measured here is the sweep's motion
  m.range_noise_m = 0.0;
  m.dropout = 0.0;
  Moving r;
  r.increment = Eigen::Translation3d(1.2, 0.1, 0.0) * Eigen::AngleAxisd(0.06, Eigen::Vector3d::UnitZ());
  sim::ScanOptions o;
  o.sweep_end = r.increment;
  r.scan = sim::simulateScan(closedRoom(), m, Eigen::Isometry3d::Identity(), o);
  return r;
}

Deskew deskewOf(const Eigen::Isometry3d& inc, Deskew::Mode mode) {
  const Eigen::AngleAxisd aa(inc.linear());
  Deskew d;
  d.mode = mode;
  d.translation_m = inc.translation();
  d.rotation_rad = aa.axis() * aa.angle();
  d.interval_s = 0.1;
  return d;
}

/// The largest distance to the walls of the valid vertices, in the room through T_room_frame, and
/// the 90th percentile.
std::pair<double, double> wallError(const RangeImage& img, const Eigen::Isometry3d& T_room_frame) {
  std::vector<double> e;
  for (const auto& v : img.vertices) {
    if (v.w() > 0.0f) e.push_back(offTheWalls(T_room_frame * v.head<3>().cast<double>()));
  }
  std::sort(e.begin(), e.end());
  return {e.back(), e[e.size() * 9 / 10]};
}

using DeskewTest = test::GpuTest;

}  // namespace

TEST_F(DeskewTest, TimesAndAzimuthUndoTheSweepOnGpuAndCpu) {
  const Moving mv = movingSweep();
  ASSERT_EQ(mv.scan.time_offset_s.size(), mv.scan.points.size());
  const SensorGeometry g = SensorGeometry::preset("kitti_hdl64");
  Preprocessor pre(ctx(), g);

  pre.run(mv.scan);
  const auto [raw_max, raw_p90] = wallError(pre.download(), Eigen::Isometry3d::Identity());
  EXPECT_GT(raw_max, 0.8);  // the end of the sweep is 1.2 m on: uncorrected, the room is smeared
  EXPECT_GT(raw_p90, 0.3);

  for (const Deskew::Mode mode : {Deskew::Mode::Times, Deskew::Mode::Azimuth}) {
    const Deskew d = deskewOf(mv.increment, mode);
    pre.run(mv.scan, nullptr, d);
    const RangeImage gpu = pre.download();
    const RangeImage cpu = preprocessCpu(mv.scan, g, d);
    // The GPU's atan and float rounding may move a point over a pixel border: nearly every pixel
    // has the same winner, and the same point lands at the same place.
    const ImageAgreement a = compareImages(gpu, cpu);
    EXPECT_GT(a.indexAgreement(), 0.999) << a.summary();
    EXPECT_LT(a.max_vertex_error_m, 1e-4f) << a.summary();
    // First order in the motion: what is left is the rotation's second-order term (half of 0.06 rad
    // either way of the middle: up to 0.5 x 0.03^2 x 20 m, ~1 cm, at the walls).
    // Deskewed into the frame of the sweep's middle: half the motion on.
    const Eigen::AngleAxisd half(0.5 * Eigen::AngleAxisd(mv.increment.linear()).angle(),
                                 Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d T_mid = Eigen::Translation3d(0.5 * mv.increment.translation()) * half;
    const auto [max_m, p90_m] = wallError(gpu, T_mid);
    EXPECT_LT(max_m, 0.03) << "mode " << static_cast<int>(mode);
    EXPECT_LT(p90_m, 0.015) << "mode " << static_cast<int>(mode);
    std::printf("deskew mode %d: off the walls max %.4f m, p90 %.4f m (raw %.3f / %.3f m)\n",
                static_cast<int>(mode), max_m, p90_m, raw_max, raw_p90);
  }
}

TEST_F(DeskewTest, TimesModeNeedsATimePerPoint) {
  Moving mv = movingSweep();
  mv.scan.time_offset_s.pop_back();
  Preprocessor pre(ctx(), SensorGeometry::preset("kitti_hdl64"));
  EXPECT_THROW(pre.run(mv.scan, nullptr, deskewOf(mv.increment, Deskew::Mode::Times)), suma::Error);
}

}  // namespace suma::preprocess
