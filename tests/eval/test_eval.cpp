// The evaluation metrics (docs/eval.md): the KITTI devkit segment metric, ATE, end drift, pairing.
// Expected values are derived by hand in the comments, not taken from runs of this code.
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "eval_test_util.hpp"
#include "suma/eval/evaluate.hpp"
#include "suma/eval/loop_truth.hpp"
#include "suma/eval/report.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/eval/svg_plot.hpp"
#include "suma/eval/timing_plot.hpp"
#include "suma/io/trajectory_io.hpp"

namespace suma::eval {
namespace {

using test::scaledPositions;
using test::straightLine;

const std::vector<double> kDevkitLengths{100, 200, 300, 400, 500, 600, 700, 800};

// ---- the devkit's segment selection, on a line of 1001 poses 1 m apart (dist[i] = i exactly) ----
//
// A segment of length L from frame f ends at the first frame i with dist[i] > f + L (strictly, as the
// devkit): i = f + L + 1. It exists while f + L + 1 <= 1000, and f runs over 0, 10, 20, ...: so
// n_L = floor((999 - L) / 10) + 1 segments, i.e. 90, 80, 70, 60, 50, 40, 30, 20 for L = 100..800,
// 440 in all.
TEST(EvalSegments, DevkitSegmentsOnAStraightLine) {
  const Trajectory gt = straightLine(1001, 1.0);
  const SegmentMetric m = computeSegmentMetric(gt, gt);
  EXPECT_EQ(m.options.step, 10u);
  EXPECT_EQ(m.options.lengths_m, kDevkitLengths);
  ASSERT_EQ(m.per_length.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_EQ(m.per_length[k].segments, 90u - 10u * k) << "length " << kDevkitLengths[k];
  ASSERT_EQ(m.segments.size(), 440u);
  for (const SegmentError& s : m.segments) {
    EXPECT_EQ(s.first % 10, 0u);
    EXPECT_EQ(s.last, s.first + static_cast<std::size_t>(s.length_m) + 1);
    EXPECT_EQ(s.t_err, 0.0);
    EXPECT_EQ(s.r_err, 0.0);
  }
}

// Translations scaled by 1.01: the relative motion of a segment is (R, 1.01 t), so the error is
// (I, 0.01 t) and t_err = 0.01 |t| / L. On the line |t| = dist[last] - dist[first] = L + 1, so every
// segment of length L has t_err = 0.01 (L + 1) / L and r_err = 0.
// Pooled over all segments (the devkit): t_err = 0.01 * sum_L n_L (L + 1) / L / 440
//   = 0.01 * (1 + (90/100 + 80/200 + 70/300 + 60/400 + 50/500 + 40/600 + 30/700 + 20/800) / 440)
//   = 0.01 * (1 + 1.917857142857.. / 440) = 0.0100435876623..  (1.00436 %), whereas the mean of the
// per-length means would be 0.01 * (1 + (1/8) sum_L 1/L) = 0.0100339732..: the test tells them apart.
TEST(EvalSegments, OnePercentScaleErrorIsPooledOverAllSegments) {
  const Trajectory gt = straightLine(1001, 1.0);
  const SegmentMetric m = computeSegmentMetric(scaledPositions(gt, 1.01), gt);
  ASSERT_EQ(m.segments.size(), 440u);
  for (const SegmentError& s : m.segments) {
    EXPECT_NEAR(s.t_err, 0.01 * (s.length_m + 1.0) / s.length_m, 1e-14);
    EXPECT_EQ(s.r_err, 0.0);
  }
  const double sum_n_over_l =
      90.0 / 100 + 80.0 / 200 + 70.0 / 300 + 60.0 / 400 + 50.0 / 500 + 40.0 / 600 + 30.0 / 700 + 20.0 / 800;
  EXPECT_NEAR(m.t_err, 0.01 * (1.0 + sum_n_over_l / 440.0), 1e-14);
  EXPECT_NEAR(SegmentMetric::percent(m.t_err), 1.0043587662337662, 1e-12);
  for (std::size_t k = 0; k < 8; ++k) {
    const double L = kDevkitLengths[k];
    EXPECT_NEAR(m.per_length[k].t_err, 0.01 * (L + 1) / L, 1e-14);
  }
}

// A sideways slip and a short forward motion: est position i = (0.99 i, -0.02 i, 0) on gt's line along
// x (identity rotations). Every segment f -> f + L + 1 has error (-0.01, -0.02, 0) (L + 1) / L in the
// sensor axes; the signed means keep the signs that the mean of norms (t_err) loses.
TEST(EvalSegments, SignedErrorComponentsShowTheDirection) {
  const Trajectory gt = straightLine(1001, 1.0);
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double x = static_cast<double>(i);
    est[i].T_world_sensor.translation() = Eigen::Vector3d(0.99 * x, -0.02 * x, 0.0);
  }
  const SegmentMetric m = computeSegmentMetric(est, gt);
  ASSERT_EQ(m.segments.size(), 440u);
  for (const SegmentError& s : m.segments) {
    const double k = (s.length_m + 1.0) / s.length_m;
    EXPECT_NEAR(s.t_err_xyz.x(), -0.01 * k, 1e-13);
    EXPECT_NEAR(s.t_err_xyz.y(), -0.02 * k, 1e-13);
    EXPECT_EQ(s.t_err_xyz.z(), 0.0);
    EXPECT_NEAR(s.t_err_xyz.norm(), s.t_err, 1e-15);
  }
  EXPECT_NEAR(m.t_err_xyz.y(), 2.0 * m.t_err_xyz.x(), 1e-13);
  EXPECT_NEAR(m.t_err_xyz.norm(), m.t_err, 1e-13);  // one direction everywhere: mean of norms = norm of mean
  // The axes are the sensor's (ground truth at the segment end): the same positions with both
  // sensors turned 90 deg left (driving sideways, world x is the sensor's -y) give the world error
  // (-0.01, -0.02, 0) k in sensor axes: Rz(90)^T (-0.01, -0.02, 0) = (-0.02, +0.01, 0).
  Trajectory gt_turned = gt, est_turned = est;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t i = 0; i < gt.size(); ++i) {
    gt_turned[i].T_world_sensor.linear() = Rz;
    est_turned[i].T_world_sensor.linear() = Rz;
  }
  const SegmentMetric turned = computeSegmentMetric(est_turned, gt_turned);
  ASSERT_EQ(turned.segments.size(), 440u);
  for (const SegmentError& s : turned.segments) {
    const double k = (s.length_m + 1.0) / s.length_m;
    EXPECT_NEAR(s.t_err_xyz.x(), -0.02 * k, 1e-13);
    EXPECT_NEAR(s.t_err_xyz.y(), 0.01 * k, 1e-13);
  }
  // With no segment the means are NaN (printed n/a / null).
  const SegmentMetric none = computeSegmentMetric(straightLine(5, 1.0), straightLine(5, 1.0));
  EXPECT_TRUE(std::isnan(none.t_err_xyz.x()));
}

// A constant yaw rate error: est pose i = (Rz(w i), gt position). A segment f -> l = f + L + 1 then
// has rotation error Rz(w (L + 1)), so r_err = w (L + 1) / L (rad/m); in deg/100 m times 18000/pi.
TEST(EvalSegments, ConstantYawRateError) {
  const double w = 1e-3;  // rad per frame
  const Trajectory gt = straightLine(1001, 1.0);
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i].T_world_sensor.linear() =
        Eigen::AngleAxisd(w * static_cast<double>(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  const SegmentMetric m = computeSegmentMetric(est, gt);
  ASSERT_EQ(m.segments.size(), 440u);
  for (const SegmentError& s : m.segments) EXPECT_NEAR(s.r_err, w * (s.length_m + 1) / s.length_m, 1e-14);
  EXPECT_NEAR(SegmentMetric::degPer100m(m.per_length[0].r_err), w * 101.0 / 100.0 * 18000.0 / M_PI, 1e-9);
}

// Short-drive mode: 10..50 m from every frame. Line of 201 poses 0.5 m apart (dist[i] = i/2): a
// segment of L from f ends at i = f + 2L + 1 <= 200, so f = 0..199-2L: 200 - 2L segments (180, 160,
// 140, 120, 100).
TEST(EvalSegments, ShortDriveModeStartsAtEveryFrame) {
  const SegmentOptions o = SegmentOptions::shortDrives();
  EXPECT_EQ(o.lengths_m, (std::vector<double>{10, 20, 30, 40, 50}));
  EXPECT_EQ(o.step, 1u);
  const Trajectory gt = straightLine(201, 0.5);
  const SegmentMetric m = computeSegmentMetric(gt, gt, o);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(m.per_length[k].segments, 180u - 20u * k);
  EXPECT_EQ(m.segments.size(), 700u);
  SegmentOptions custom{{25}, 7};  // configurable: one length, every 7th frame: f = 0, 7, .., <= 149
  EXPECT_EQ(computeSegmentMetric(gt, gt, custom).segments.size(), 22u);
}

TEST(EvalSegments, NoSegmentFitsGivesNaNNotZero) {
  const Trajectory gt = straightLine(50, 1.0);  // 49 m < 100 m
  const SegmentMetric m = computeSegmentMetric(gt, gt);
  EXPECT_TRUE(m.segments.empty());
  EXPECT_TRUE(std::isnan(m.t_err));
  EXPECT_TRUE(std::isnan(m.r_err));
}

TEST(EvalSegments, BadOptionsAndSizesThrow) {
  const Trajectory gt = straightLine(20, 1.0);
  EXPECT_THROW(computeSegmentMetric(gt, gt, SegmentOptions{{}, 10}), ConfigError);
  EXPECT_THROW(computeSegmentMetric(gt, gt, SegmentOptions{{10, -5}, 10}), ConfigError);
  EXPECT_THROW(computeSegmentMetric(gt, gt, SegmentOptions{{10}, 0}), ConfigError);
  EXPECT_THROW(computeSegmentMetric(straightLine(19, 1.0), gt), Error);
}

// The devkit's angle is acos(clamp(0.5 (trace - 1))); ours is atan2 of the same sine and cosine.
TEST(EvalSegments, RotationAngleEqualsTheDevkitFormula) {
  EXPECT_EQ(rotationAngle(Eigen::Matrix3d::Identity()), 0.0);
  for (double a : {1e-3, 0.01, 0.3, 1.0, 2.0, 3.0, M_PI}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const double devkit = std::acos(std::max(std::min(0.5 * (R.trace() - 1.0), 1.0), -1.0));
    EXPECT_NEAR(rotationAngle(R), a, 1e-12);
    EXPECT_NEAR(rotationAngle(R), devkit, 2e-8) << a;  // acos loses digits near 0 and pi
  }
}

// ---- the real KITTI ground truth, sequence 00 (4541 poses, 3.7 km) ----

Trajectory kitti00(const std::string& path) { return io::readKittiPoses(path); }

TEST(EvalKitti00, AgainstItselfEverythingIsExactlyZero) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory gt = kitti00(path);
  ASSERT_EQ(gt.size(), 4541u);
  const EvalReport r = evaluate(pairByIndex(gt, gt, "est", "gt"), {});
  EXPECT_GT(r.segments.segments.size(), 3000u);
  EXPECT_EQ(r.segments.t_err, 0.0);
  EXPECT_EQ(r.segments.r_err, 0.0);
  EXPECT_EQ(r.drift.end_error_m, 0.0);
  EXPECT_EQ(computeAte(gt, gt, Alignment::kNone).max_m, 0.0);
  // The SVD of the alignment is not bit-exact: its residual is at the 1e-13 m level.
  EXPECT_LT(r.ate.max_m, 1e-9);
  EXPECT_LT(computeAte(gt, gt, Alignment::kSim3).max_m, 1e-9);
  EXPECT_GT(r.drift.path_length_m, 3700.0);
}

// The devkit's layout, checked against its definition on the real distances: first frames every 10,
// lengths 100..800, last = first frame with dist > dist[first] + L, and every (first, L) whose length
// fits is there.
TEST(EvalKitti00, SegmentsFollowTheDevkitDefinition) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory gt = kitti00(path);
  const std::vector<double> dist = trajectoryDistances(gt);
  const SegmentMetric m = computeSegmentMetric(gt, gt);
  std::size_t expected = 0;
  for (std::size_t f = 0; f < gt.size(); f += 10) {
    for (double L : kDevkitLengths) expected += dist.back() > dist[f] + L ? 1 : 0;
  }
  EXPECT_EQ(m.segments.size(), expected);
  for (const SegmentError& s : m.segments) {
    EXPECT_EQ(s.first % 10, 0u);
    EXPECT_GT(dist[s.last], dist[s.first] + s.length_m);
    EXPECT_LE(dist[s.last - 1], dist[s.first] + s.length_m);
  }
}

// Scaling all positions by 1.01 scales every relative translation: per segment the error is
// (I, 0.01 R_f^T (p_l - p_f)), so t_err = 0.01 |p_l - p_f| / L, r_err = 0. The chord |p_l - p_f| is
// at most the path dist[l] - dist[f], which overshoots L by up to one step: t_err is not exactly 1 %
// but <= 1 % * (dist[l] - dist[f]) / L. The end drift is 0.01 |p_last - p_0|.
TEST(EvalKitti00, OnePercentScaleError) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory gt = kitti00(path);
  const Trajectory est = scaledPositions(gt, 1.01);
  const EvalReport r = evaluate(pairByIndex(est, gt, "est", "gt"), {});
  const std::vector<double> dist = trajectoryDistances(gt);
  double sum = 0.0;
  for (const SegmentError& s : r.segments.segments) {
    const double chord =
        (gt[s.last].T_world_sensor.translation() - gt[s.first].T_world_sensor.translation()).norm();
    EXPECT_NEAR(s.t_err, 0.01 * chord / s.length_m, 1e-12);
    EXPECT_LE(s.t_err, 0.01 * (dist[s.last] - dist[s.first]) / s.length_m + 1e-12);
    EXPECT_EQ(s.r_err, 0.0);
    sum += 0.01 * chord / s.length_m;
  }
  EXPECT_NEAR(r.segments.t_err, sum / static_cast<double>(r.segments.segments.size()), 1e-12);
  const double end =
      (gt.back().T_world_sensor.translation() - gt.front().T_world_sensor.translation()).norm();
  EXPECT_NEAR(r.drift.end_error_m, 0.01 * end, 1e-9);
  // Sim(3) alignment undoes the scale: scale 1/1.01, residual ~0.
  const AteResult sim = computeAte(est, gt, Alignment::kSim3);
  EXPECT_NEAR(sim.est_to_gt.scale, 1.0 / 1.01, 1e-12);
  EXPECT_LT(sim.max_m, 1e-9);
}

// A change of world frame (est = T * gt) changes no relative motion and is undone by the alignment.
TEST(EvalKitti00, RigidlyTransformedCopy) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory gt = kitti00(path);
  const Eigen::Isometry3d T = test::someRigidTransform();
  const Trajectory est = test::transformed(gt, T);
  const EvalReport r = evaluate(pairByIndex(est, gt, "est", "gt"), {});
  EXPECT_LT(r.segments.t_err, 1e-12);
  EXPECT_LT(r.segments.r_err, 1e-12);
  EXPECT_LT(r.drift.end_error_m, 1e-9);
  EXPECT_LT(r.ate.rmse_m, 1e-9);
  EXPECT_TRUE(r.ate.est_to_gt.R.isApprox(T.linear().transpose(), 1e-12));
  EXPECT_GT(computeAte(est, gt, Alignment::kNone).rmse_m, 100.0);
}

// The one quantile: linear between the neighbouring ranks (numpy's default), NaN for no values.
TEST(EvalStatistics, QuantileInterpolatesBetweenRanks) {
  const std::vector<double> v = {10.0, 1.0, 4.0, 2.0, 3.0};  // sorted: 1 2 3 4 10
  EXPECT_EQ(quantile(v, 0.0), 1.0);
  EXPECT_EQ(quantile(v, 1.0), 10.0);
  EXPECT_EQ(quantile(v, 0.5), 3.0);
  EXPECT_EQ(quantile(v, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.95), 4.0 + 0.8 * 6.0);  // position 3.8: numpy.quantile gives 8.8
  EXPECT_DOUBLE_EQ(quantile(v, 0.1), 1.4);               // position 0.4
  EXPECT_EQ(median({1.0, 2.0, 3.0, 10.0}), 2.5);         // the mean of the middle two, as numpy.median
  EXPECT_EQ(median({0.1, 0.7}), 0.5 * (0.1 + 0.7));      // bit for bit
  EXPECT_EQ(median({7.0}), 7.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_THROW(quantile(v, 1.5), Error);
  EXPECT_THROW(quantile(v, std::nan("")), Error);
}

// A constant position offset c: without alignment every error is |c| (rmse = mean = median = max);
// with alignment it vanishes; relative motions and the drift see nothing.
TEST(EvalKitti00, ConstantOffset) {
  SUMA_REQUIRE_KITTI_POSES(path, "00");
  const Trajectory gt = kitti00(path);
  Trajectory est = gt;
  const Eigen::Vector3d c(3.0, -4.0, 12.0);  // |c| = 13
  for (auto& p : est) p.T_world_sensor.translation() += c;
  const AteResult none = computeAte(est, gt, Alignment::kNone);
  for (double v : {none.rmse_m, none.mean_m, none.median_m, none.max_m}) EXPECT_NEAR(v, 13.0, 1e-12);
  EXPECT_LT(computeAte(est, gt, Alignment::kSe3).rmse_m, 1e-9);
  EXPECT_LT(computeSegmentMetric(est, gt).t_err, 1e-12);
  EXPECT_LT(computeEndDrift(est, gt).end_error_m, 1e-9);
}

// ---- ATE, alignment and drift on small hand-made sets ----

TEST(EvalAlignment, RecoversAKnownSimilarity) {
  std::vector<Eigen::Vector3d> src, dst;
  const Eigen::Isometry3d T = test::someRigidTransform();
  for (int i = 0; i < 50; ++i) {
    src.emplace_back(std::sin(i * 0.7) * 10, std::cos(i * 1.3) * 5, 0.1 * i);
    dst.push_back(2.5 * (T.linear() * src.back()) + T.translation());
  }
  const Similarity s = alignPoints(src, dst, Alignment::kSim3);
  EXPECT_NEAR(s.scale, 2.5, 1e-12);
  EXPECT_TRUE(s.R.isApprox(T.linear(), 1e-12));
  EXPECT_TRUE(s.t.isApprox(T.translation(), 1e-12));
  EXPECT_NEAR(alignPoints(src, dst, Alignment::kSe3).scale, 1.0, 0.0);
  EXPECT_THROW(alignPoints(src, {}, Alignment::kSe3), Error);
  EXPECT_THROW(alignPoints({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
                           {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()}, Alignment::kSim3),
               Error);
}

// Errors 1, 2, 3, 10 (no alignment): rmse sqrt((1+4+9+100)/4) = sqrt(28.5), mean 4, median
// (2+3)/2 = 2.5 (numpy's convention for an even count), max 10.
TEST(EvalAte, StatisticsWithoutAlignment) {
  Trajectory gt = straightLine(4, 1.0), est = gt;
  const double dy[4] = {1, 2, 3, 10};
  for (int i = 0; i < 4; ++i) est[static_cast<std::size_t>(i)].T_world_sensor.translation().y() += dy[i];
  const AteResult a = computeAte(est, gt, Alignment::kNone);
  EXPECT_DOUBLE_EQ(a.rmse_m, std::sqrt(28.5));
  EXPECT_DOUBLE_EQ(a.mean_m, 4.0);
  EXPECT_DOUBLE_EQ(a.median_m, 2.5);
  EXPECT_DOUBLE_EQ(a.max_m, 10.0);
  est.pop_back();
  EXPECT_THROW(computeAte(est, gt), Error);
}

// 1001 poses 1 m apart, est translations scaled by 1.01: the estimate ends at 1010 m instead of
// 1000 m: 10 m of drift, 1 % of the 1000 m path. A start rotated and shifted changes nothing.
TEST(EvalDrift, EndPointAfterAligningTheFirstPoses) {
  const Trajectory gt = straightLine(1001, 1.0);
  Trajectory est = test::transformed(scaledPositions(gt, 1.01), test::someRigidTransform());
  const EndDrift d = computeEndDrift(est, gt);
  EXPECT_DOUBLE_EQ(d.path_length_m, 1000.0);
  EXPECT_NEAR(d.end_error_m, 10.0, 1e-9);
  EXPECT_NEAR(d.percent(), 1.0, 1e-11);
}

// ---- pairing ----

// A loop's relative pose against the reference's: exact, 1 m off, 3 deg off, and one whose scan the
// reference does not have (left out).
TEST(EvalLoopTruth, CountsTheLoopsOffTheReference) {
  Trajectory truth;
  for (int i = 0; i < 40; ++i) {  // a circle of 20 m radius, the sensor looking along it
    const double a = 0.15 * i;
    StampedPose p;
    p.timestamp_s = 0.1 * i;
    p.T_world_sensor = Eigen::Translation3d(20.0 * std::cos(a), 20.0 * std::sin(a), 0.01 * i) *
                       Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ());
    truth.push_back(p);
  }
  auto rel = [&](std::size_t from, std::size_t to) {
    return truth[from].T_world_sensor.inverse() * truth[to].T_world_sensor;
  };
  std::vector<RelativePose> loops = {
      {2, 38, rel(2, 38)},
      {3, 39, rel(3, 39) * Eigen::Translation3d(0.0, 1.0, 0.0)},
      {1, 37, rel(1, 37) * Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitX())},
      {5, 40, Eigen::Isometry3d::Identity()},
  };
  const RelativePoseCheck c = checkRelativePoses(loops, truth);
  EXPECT_EQ(c.checked, 3u);
  EXPECT_EQ(c.off, 2u);
  EXPECT_NEAR(c.worst_m, 1.0, 1e-9);
  EXPECT_EQ(c.worst_from, 3u);
  EXPECT_EQ(c.worst_to, 39u);
  EXPECT_NEAR(c.worst_deg, 3.0, 1e-9);
  EXPECT_EQ(checkRelativePoses(loops, truth, 1.5, 5.0).off, 0u);  // the thresholds are the caller's
  loops.resize(1);
  const RelativePoseCheck exact = checkRelativePoses(loops, truth);
  EXPECT_EQ(exact.off, 0u);
  EXPECT_LT(exact.worst_m, 1e-9);
}

TEST(EvalAssociation, ByIndexNeedsEqualLengthsAndNamesBothFiles) {
  const Trajectory a = straightLine(10, 1.0), b = straightLine(12, 1.0);
  SUMA_EXPECT_INPUT_ERROR(pairByIndex(a, b, "est.txt", "gt.txt"), "est.txt", "gt.txt", "10 poses", "has 12");
  EXPECT_EQ(pairByIndex(a, a, "e", "g").est.size(), 10u);
}

// gt at 0.0, 0.1, ..., 0.9 s; est at the same times + 4 ms, without the one near 0.5 s: 9 pairs,
// each 4 ms apart. Ties go to the earlier est stamp, as in evo.
TEST(EvalAssociation, ByTimestampNearestWithinMaxDt) {
  const Trajectory gt = straightLine(10, 1.0);
  Trajectory est;
  for (std::size_t i = 0; i < 10; ++i) {
    if (i == 5) continue;
    StampedPose p = gt[i];
    p.timestamp_s += 0.004;
    est.push_back(p);
  }
  const PairedTrajectories p = pairByTimestamp(est, gt, "est", "gt", 0.01);
  EXPECT_EQ(p.gt.size(), 9u);  // gt 0.5 s has no est within 10 ms
  EXPECT_NEAR(p.worst_dt_s, 0.004, 1e-12);
  for (std::size_t k = 0; k < p.gt.size(); ++k)
    EXPECT_NEAR(p.est[k].timestamp_s - p.gt[k].timestamp_s, 0.004, 1e-12);
  // Equidistant: est at 1.0 and 2.0 s, gt at 1.5 s pairs with 1.0 s.
  Trajectory e2 = straightLine(2, 1.0), g2 = straightLine(2, 1.0);
  e2[0].timestamp_s = 1.0, e2[1].timestamp_s = 2.0, g2[0].timestamp_s = 1.5, g2[1].timestamp_s = 2.0;
  const PairedTrajectories p2 = pairByTimestamp(e2, g2, "e", "g", 0.5);
  EXPECT_EQ(p2.est[0].timestamp_s, 1.0);
  // Clocks that do not overlap: a clear error.
  for (auto& x : est) x.timestamp_s += 1000.0;
  SUMA_EXPECT_INPUT_ERROR(pairByTimestamp(est, gt, "est.tum", "gt.tum", 0.01), "est.tum", "only 0 of 10",
                          "same clock");
}

// ---- reports ----

TEST(EvalReportText, JsonAndTableSayWhenNoSegmentFits) {
  const Trajectory gt = straightLine(50, 1.0);
  EvalReport r = evaluate(pairByIndex(scaledPositions(gt, 1.01), gt, "est \"a\".txt", "gt.txt"), {});
  r.format = "kitti";
  const std::string json = formatJson(r), table = formatTable(r);
  for (const char* s : {"\"est\": \"est \\\"a\\\".txt\"", "\"segments\": 0,", "\"t_err_percent\": null",
                        "\"alignment\": \"se3\"", "\"path_length_m\": 49,", "\"percent_of_path\": "}) {
    EXPECT_NE(json.find(s), std::string::npos) << s << " not in\n" << json;
  }
  EXPECT_NE(table.find("no segment fits"), std::string::npos) << table;
  EXPECT_NE(table.find("n/a"), std::string::npos) << table;
}

// A path in the x-z plane (KITTI's cam0 frame, y down) is drawn as x-z; equal scale; labels escaped.
TEST(EvalSvgPlot, TopViewPicksThePlaneOfTheGroundTruth) {
  PlotInput in;
  for (int i = 0; i <= 100; ++i) {
    in.gt.emplace_back(i, 0.01 * (i % 3), 0.5 * i);
    in.est.emplace_back(i, 0.0, 0.51 * i);
  }
  in.est_label = "est <a&b>";
  const std::string svg = svgPlot(in);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("x to the right, z up"), std::string::npos);
  EXPECT_NE(svg.find("est &lt;a&amp;b&gt;"), std::string::npos);
  EXPECT_NE(svg.find(" m</text>"), std::string::npos);  // scale bar
  std::size_t polylines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1))
    ++polylines;
  EXPECT_EQ(polylines, 2u);
  EXPECT_NE(svgPlot(in, PlotPlane::kXY).find("x to the right, y up"), std::string::npos);
  EXPECT_THROW(parsePlotPlane("top"), ConfigError);
}

// Stacked: every stage an area whose top is the running sum of the stages before it and its own,
// the wall time still a line; x values (metres) place the points and label the axis.
TEST(EvalTimingPlot, StackedAreasAndGivenXValues) {
  TimingPlotInput in;
  in.stacked = true;
  in.ms = {{"wall", {10, 10, 10}}, {"a", {2, 2, 2}}, {"b", {3, 3, 3}}};
  in.x = {0.0, 1.0, 4.0};
  in.x_label = "distance (m)";
  const std::string svg = svgTimingPlot(in);
  EXPECT_EQ(svg.find("<polyline data-series=\"a\""), std::string::npos);
  ASSERT_NE(svg.find("<polygon data-series=\"a\""), std::string::npos);
  ASSERT_NE(svg.find("<polygon data-series=\"b\""), std::string::npos);
  EXPECT_NE(svg.find("<polyline data-series=\"wall\""), std::string::npos);
  EXPECT_NE(svg.find("distance (m)"), std::string::npos);
  auto firstPoint = [&](const std::string& tag) {
    const std::size_t at = svg.find(tag);
    const std::size_t p0 = svg.find("points=\"", at) + 8;
    const std::string pt = svg.substr(p0, svg.find(' ', p0) - p0);
    return std::make_pair(std::stod(pt.substr(0, pt.find(','))), std::stod(pt.substr(pt.find(',') + 1)));
  };
  const auto a = firstPoint("<polygon data-series=\"a\""), b = firstPoint("<polygon data-series=\"b\"");
  const auto wall = firstPoint("<polyline data-series=\"wall\"");
  EXPECT_GT(a.second, b.second);     // b (2 + 3 ms) reaches higher than a (2 ms)
  EXPECT_GT(b.second, wall.second);  // and the wall line (10 ms) above both
  // x: the second point (1 m of 4) a quarter of the way across
  const std::size_t p0 = svg.find("points=\"", svg.find("<polyline data-series=\"wall\"")) + 8;
  std::istringstream pts(svg.substr(p0, svg.find('"', p0) - p0));
  std::string p1, p2, p3;
  pts >> p1 >> p2 >> p3;
  const double x1 = std::stod(p1), x2 = std::stod(p2), x3 = std::stod(p3);
  EXPECT_NEAR((x2 - x1) / (x3 - x1), 0.25, 1e-3);
  in.x.pop_back();
  EXPECT_THROW(svgTimingPlot(in), Error);
}

// timing.svg: one polyline per series with one point per scan, the points inside the panel, the
// largest value at the panel's top line region, labels escaped; series of unequal length throw.
TEST(EvalTimingPlot, OnePolylinePerSeriesWithAPointPerScan) {
  TimingPlotInput in;
  in.title = "run <a&b>";
  const std::size_t n = 37;
  PlotSeries wall{"wall", {}}, icp{"icp", {}}, surfels{"slots in use", {}};
  for (std::size_t i = 0; i < n; ++i) {
    wall.values.push_back(40.0 + static_cast<double>(i));
    icp.values.push_back(i % 2 ? 5.0 : 0.0);
    surfels.values.push_back(1000.0 * static_cast<double>(i));
  }
  in.ms = {wall, icp};
  in.counts = {surfels};
  const std::string svg = svgTimingPlot(in);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("run &lt;a&amp;b&gt;"), std::string::npos);
  EXPECT_NE(svg.find("surfels (k)"), std::string::npos);
  std::vector<std::string> labels;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) {
    const std::size_t l0 = svg.find("data-series=\"", at) + 13;
    labels.push_back(svg.substr(l0, svg.find('"', l0) - l0));
    const std::size_t p0 = svg.find("points=\"", at) + 8;
    std::istringstream points(svg.substr(p0, svg.find('"', p0) - p0));
    std::string pt;
    std::vector<double> xs, ys;
    while (points >> pt) {
      const auto comma = pt.find(',');
      ASSERT_NE(comma, std::string::npos) << pt;
      xs.push_back(std::stod(pt.substr(0, comma)));
      ys.push_back(std::stod(pt.substr(comma + 1)));
    }
    ASSERT_EQ(xs.size(), n) << labels.back();
    for (std::size_t i = 1; i < n; ++i) EXPECT_GT(xs[i], xs[i - 1]);  // over the scan index
    if (labels.back() == "wall") {
      EXPECT_LT(ys.back(), ys.front());  // rising values go up
    }
    if (labels.back() == "icp") {
      EXPECT_NE(ys[0], ys[1]);
    }
  }
  EXPECT_EQ(labels, (std::vector<std::string>{"wall", "icp", "slots in use"}));
  in.counts[0].values.pop_back();
  EXPECT_THROW(svgTimingPlot(in), Error);
  in.counts.clear();
  EXPECT_NO_THROW(svgTimingPlot(in));
  in.ms[0].values.clear();
  in.ms[1].values.clear();
  EXPECT_THROW(svgTimingPlot(in), Error);
}

}  // namespace
}  // namespace suma::eval
