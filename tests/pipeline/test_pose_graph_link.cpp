// The seam to the pose-graph optimiser: every scan's pose and odometry edge go out, corrected
// poses come back and move the map; tracking continues from the corrected poses.
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/geo/geodesy.hpp"
#include "suma/pipeline/optimiser_link.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/sim/analytic_scene.hpp"

namespace suma::pipeline {

namespace {

using test::GpuTest;

// An optimiser stand-in that records what it receives and, once asked, returns every pose so far
// moved by `shift` (as if a loop closure had found the whole trajectory displaced).
class RecordingLink : public PoseGraphLink {
 public:
  void addPose(std::uint32_t id, double, const Eigen::Isometry3d& T) override {
    ASSERT_EQ(id, poses.size());
    poses.push_back(T);
  }
  void addEdge(const PoseGraphEdge& e) override { edges.push_back(e); }
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> takeCorrections() override {
    std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
    if (!correct_now) return out;
    correct_now = false;
    for (std::uint32_t i = 0; i < poses.size(); ++i) out.emplace_back(i, shift * poses[i]);
    return out;
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;
  bool correct_now = false;
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
};

Eigen::Isometry3d truthAt(int i) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-12.0 + 0.5 * i, -2.0, 1.73);
  T.rotate(Eigen::AngleAxisd(0.005 * i, Eigen::Vector3d::UnitZ()));
  return T;
}

}  // namespace

TEST_F(GpuTest, OdometryEdgesOutCorrectionsIn) {
  const auto scene = sim::AnalyticScene::courtyard();
  const SensorGeometry g;
  SumaPipeline suma(ctx(), PipelineConfig{});
  RecordingLink link;
  suma.setPoseGraphLink(&link);
  link.shift.translation() = Eigen::Vector3d(2.0, 0.0, 0.0);
  const Eigen::Isometry3d first_inv = truthAt(0).inverse();
  for (int i = 0; i < 20; ++i) {
    if (i == 10) link.correct_now = true;  // applied at the start of scan 10
    Scan scan = scene.renderPixelCentres(g, truthAt(i), 120.0);
    scan.timestamp_s = 0.1 * i;
    const ScanResult r = suma.process(scan);
    const Eigen::Isometry3d expected =
        (i >= 10 ? link.shift : Eigen::Isometry3d::Identity()) * first_inv * truthAt(i);
    EXPECT_LT((r.T_world_sensor.translation() - expected.translation()).norm(), 0.05) << "scan " << i;
    if (i == 9) {
      // Before the correction, the map pose of scan 5 is the odometry's.
      EXPECT_TRUE(suma.map().pose(5).isApprox(link.poses[5], 1e-12));
    }
  }
  // The map moved with the correction: the pose of scan 5 is the shifted one.
  EXPECT_LT((suma.map().pose(5).translation() - (link.shift * link.poses[5]).translation()).norm(), 1e-9);
  ASSERT_EQ(link.poses.size(), 20u);
  ASSERT_EQ(link.edges.size(), 19u);
  for (const PoseGraphEdge& e : link.edges) {
    EXPECT_EQ(e.to, e.from + 1);
    EXPECT_EQ(e.kind, PoseGraphEdge::Kind::Odometry);
    if (e.to == 10) continue;  // the edge into the scan where the correction arrived
    // Each edge is the odometry increment between the poses sent for its scans.
    const Eigen::Isometry3d rel = link.poses[e.from].inverse() * link.poses[e.to];
    EXPECT_LT((rel.translation() - e.T_from_to.translation()).norm(), 1e-6) << e.from;
    if (e.from >= 1) {
      const Eigen::SelfAdjointEigenSolver<Matrix6d> es(e.information);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "information of a tracked scan is positive definite";
    }
  }
}

namespace {

// A 250 m drive on a 60 m radius, 1 m and 0.1 s per scan, in the map frame (scan 0 at the origin).
Eigen::Isometry3d arcAt(int i) {
  const double a = i / 60.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(60.0 * std::sin(a), 60.0 * (1.0 - std::cos(a)), 0.0);
  return T;
}

struct OnlineDrive {
  std::vector<Eigen::Isometry3d> truth, final_poses;
  Eigen::Isometry3d T_enu_map_true = Eigen::Isometry3d::Identity();
  std::optional<geo::Georeference> georeference;  ///< the link's online estimate
  OnlineGnssStats stats;
  std::size_t corrections_taken = 0;
};

/// A receiver's error beside its white noise: a horizontal Gauss-Markov bias (per axis sigma_m, time
/// constant tau_s; sampled at 10 Hz like the fixes), as a consumer receiver's wander.
struct ReceiverBias {
  double sigma_m = 0.0, tau_s = 10.0;
};

/// Feeds the link as SumaPipeline does: each scan's pose continues from the corrected previous one
/// by an odometry increment with a 0.3 mrad heading bias (9 m off after 250 m), its edge with an
/// ICP-like information, and the fix of its time (0.3 m noise; every 25th fix 18 m off: multipath;
/// with `receiver` a wandering bias too, the stated accuracy then their sum, as the simulator's).
OnlineDrive driveOnline(OptimiserLink& link, bool fixes, double bias_rad = 0.0003,
                        ReceiverBias receiver = {}) {
  const int n = 250;
  const geo::LocalFrame enu(geo::Geodetic{49.0, 8.4, 110.0});
  Eigen::Isometry3d T_enu_map = Eigen::Isometry3d::Identity();
  T_enu_map.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_enu_map.translation() = Eigen::Vector3d(30.0, -20.0, 1.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3), unit(0.0, 1.0);
  const double phi = std::exp(-0.1 / receiver.tau_s);
  Eigen::Vector2d wander(receiver.sigma_m * unit(rng), receiver.sigma_m * unit(rng));
  const Eigen::Isometry3d bias(Eigen::AngleAxisd(bias_rad, Eigen::Vector3d::UnitZ()));
  Matrix6d icp = Matrix6d::Zero();
  icp.diagonal() << 4e4, 2e4, 8e4, 9e6, 6e6, 3e6;
  OnlineDrive d;
  std::vector<Eigen::Isometry3d> cur;
  for (int i = 0; i < n; ++i) {
    d.truth.push_back(arcAt(i));
    const auto corr = link.takeCorrections();
    d.corrections_taken += corr.empty() ? 0 : 1;
    for (const auto& [id, T] : corr) cur[id] = T;
    const Eigen::Isometry3d inc =
        i == 0 ? Eigen::Isometry3d::Identity() : Eigen::Isometry3d(arcAt(i - 1).inverse() * arcAt(i) * bias);
    cur.push_back(i == 0 ? arcAt(0) : orthonormalised(cur.back() * inc));
    link.addPose(static_cast<std::uint32_t>(i), 0.1 * i, cur.back());
    if (i > 0) {
      PoseGraphEdge e;
      e.from = static_cast<std::uint32_t>(i - 1);
      e.to = static_cast<std::uint32_t>(i);
      e.T_from_to = inc;
      e.information = icp;
      link.addEdge(e);
    }
    if (!fixes) continue;
    Eigen::Vector3d p =
        T_enu_map * d.truth.back().translation() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 25 == 12) p += Eigen::Vector3d(15.0, -10.0, 0.0);
    if (receiver.sigma_m > 0.0) {
      wander = phi * wander +
               receiver.sigma_m * std::sqrt(1.0 - phi * phi) * Eigen::Vector2d(unit(rng), unit(rng));
      p.head<2>() += wander;
    }
    const geo::Geodetic g = enu.toWgs84(p);
    GnssFix f;
    f.timestamp_s = 0.1 * i;
    f.latitude_deg = g.latitude_deg;
    f.longitude_deg = g.longitude_deg;
    f.altitude_m = g.altitude_m;
    f.horizontal_accuracy_m = std::hypot(0.3, receiver.sigma_m);
    f.vertical_accuracy_m = 0.3;
    f.quality = gnss_quality::kGps;
    link.addFix(f);
  }
  link.updateGnss();
  link.waitIdle();
  for (const auto& [id, T] : link.takeCorrections()) cur[id] = T;
  d.final_poses = cur;
  d.stats = link.gnssStats();
  d.T_enu_map_true = T_enu_map;
  d.georeference = link.gnssGeoreference();
  return d;
}

double maxError(const OnlineDrive& d) {
  double e = 0.0;
  for (std::size_t i = 0; i < d.truth.size(); ++i)
    e = std::max(e, (d.final_poses[i].translation() - d.truth[i].translation()).norm());
  return e;
}

/// The largest horizontal error on the Earth: the online estimate's ENU (its origin is the first
/// fix, here the origin the fixes were made at, within the first fix's noise) against the truth's,
/// both re-centred on their first scan's position so that the origin's offset drops out.
double maxEnuError(const OnlineDrive& d) {
  const Eigen::Isometry3d& T = d.georeference->T_enu_map;
  const Eigen::Vector3d e0 = T * d.final_poses[0].translation(),
                        t0 = d.T_enu_map_true * d.truth[0].translation();
  double e = 0.0;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Vector3d a = T * d.final_poses[i].translation() - e0,
                          b = d.T_enu_map_true * d.truth[i].translation() - t0;
    e = std::max(e, (a - b).head<2>().norm());
  }
  return e;
}

}  // namespace

TEST(OptimiserLinkGnss, OnlinePriorsBendADriftedChainOntoTheFixes) {
  OptimiserLink without;  // GNSS factors off: the fixes are ignored, nothing is ever optimised
  const OnlineDrive odo = driveOnline(without, true);
  EXPECT_EQ(odo.corrections_taken, 0u);
  EXPECT_EQ(odo.stats.fixes, 0u);
  EXPECT_GT(maxError(odo), 5.0);

  OptimiserLinkOptions o;
  o.gnss = true;
  OptimiserLink link(o);
  const OnlineDrive d = driveOnline(link, true);
  // The frame needs a turn of the drive (no attitude: 6 DOF, fixes off a line): not at once.
  ASSERT_TRUE(d.stats.first_scan.has_value()) << d.stats.refusal;
  EXPECT_GE(*d.stats.first_scan, 9u);
  EXPECT_GT(d.stats.updates, 10u);
  // The drift is found at scan 190 (the fixes cannot tell less from their own 0.3 m error); from
  // then on the corrections flow during the drive, through takeCorrections.
  ASSERT_TRUE(d.stats.priors_from_scan.has_value());
  EXPECT_GE(d.corrections_taken, (250u - *d.stats.priors_from_scan) / 10u - 1u);  // the last at the end
  EXPECT_EQ(d.stats.gated_out, 10u) << "the 10 multipath fixes, and no good one";
  EXPECT_GE(d.stats.priors, 235u);
  EXPECT_LE(d.stats.priors, 240u);
  ASSERT_TRUE(d.georeference.has_value());
  EXPECT_LT(maxEnuError(d), 0.6) << "odometry alone: " << maxError(odo);  // measured 5.58 -> 0.30 m
  // Only the frame's transform is unknown to the graph: the map frame stays the first scan's.
  EXPECT_LT(d.final_poses[0].translation().norm(), 1e-9);
  // The dead-reckoned chain fails the rigid fit: the odometry was loosened to its calibration.
  ASSERT_TRUE(d.stats.drift_scan.has_value());
  EXPECT_DOUBLE_EQ(d.stats.odometry_sigma_m, o.edge_sigma_m);
}

/// The largest distance between the final poses of two runs of the same drive.
double maxDifference(const OnlineDrive& a, const OnlineDrive& b) {
  double e = 0.0;
  for (std::size_t i = 0; i < a.final_poses.size(); ++i)
    e = std::max(e, (a.final_poses[i].translation() - b.final_poses[i].translation()).norm());
  return e;
}

TEST(OptimiserLinkGnss, AGoodOdometryIsNotBentOntoNoisyFixes) {
  // No drift: the rigid fit explains the fixes, so no prior enters the graph (decision 110) and the
  // chain is the one of a run without GNSS factors, placed on the Earth by the online frame.
  OptimiserLink without;
  const OnlineDrive odo = driveOnline(without, true, 0.0);
  OptimiserLinkOptions o;
  o.gnss = true;
  OptimiserLink link(o);
  const OnlineDrive d = driveOnline(link, true, 0.0);
  ASSERT_TRUE(d.stats.first_scan.has_value()) << d.stats.refusal;
  EXPECT_GT(d.stats.updates, 10u) << "the frame is estimated at every update";
  EXPECT_FALSE(d.stats.drift_scan.has_value()) << d.stats.drift_reason;
  EXPECT_EQ(d.stats.priors, 0u);
  EXPECT_FALSE(d.stats.priors_from_scan.has_value());
  EXPECT_EQ(d.corrections_taken, 0u);
  EXPECT_EQ(maxDifference(d, odo), 0.0);
  ASSERT_TRUE(d.georeference.has_value());
  const double rigid = maxEnuError(d);
  EXPECT_LT(rigid, 0.15);  // measured 0.06 m; the old default (2 mm priors) 0.08 m, loose below 0.26 m
  // Forced to the edges' sigma, the same drive follows the fixes' noise.
  o.gnss_odometry_sigma_m = o.edge_sigma_m;
  OptimiserLink loose(o);
  const OnlineDrive l = driveOnline(loose, true, 0.0);
  ASSERT_TRUE(l.georeference.has_value());
  EXPECT_GT(l.stats.priors, 200u);
  EXPECT_GT(maxEnuError(l), 2.0 * rigid);
}

TEST(OptimiserLinkGnss, AReceiversWanderingBiasDoesNotBendAGoodOdometry) {
  // The KITTI 00 finding of issue 16: fixes with a 1 m Gauss-Markov bias (stating their summed
  // accuracy, so the rigid fit's residual is within it) and a good odometry. Priors weighted as
  // independent fixes would pull the chain onto the bias: the old default (2 mm per scan from the
  // first estimate) does; the default waits for drift and keeps the chain.
  const ReceiverBias receiver{1.0, 10.0};
  OptimiserLink without;
  const OnlineDrive odo = driveOnline(without, true, 0.0, receiver);
  OptimiserLinkOptions o;
  o.gnss = true;
  OptimiserLink link(o);
  const OnlineDrive d = driveOnline(link, true, 0.0, receiver);
  ASSERT_TRUE(d.stats.first_scan.has_value()) << d.stats.refusal;
  EXPECT_FALSE(d.stats.drift_scan.has_value()) << d.stats.drift_reason;
  EXPECT_EQ(d.stats.priors, 0u);
  EXPECT_EQ(maxDifference(d, odo), 0.0);
  o.gnss_odometry_sigma_m = 0.002;
  OptimiserLink old_default(o);
  const OnlineDrive b = driveOnline(old_default, true, 0.0, receiver);
  EXPECT_GT(b.stats.priors, 200u);
  // The bent chain's shape is wrong by a good part of the bias; the default's is exact.
  EXPECT_GT(maxError(b), 0.3) << "the old default follows the bias";
  EXPECT_LT(maxError(d), 1e-9);
}

TEST(OptimiserLinkGnss, WithoutFixesTheGnssLinkChangesNothing) {
  OptimiserLinkOptions o;
  o.gnss = true;
  OptimiserLink link(o);
  const OnlineDrive d = driveOnline(link, false);
  EXPECT_FALSE(d.stats.first_scan.has_value());
  EXPECT_EQ(d.corrections_taken, 0u);
  EXPECT_EQ(link.optimiser().stats().requests, 0u);
}

// The graph process's mode (decision 104): it cannot know whether fixes will come.
TEST(OptimiserLinkGnss, FromTheFirstFixIsTheGnssLinkOnceAFixCame) {
  OptimiserLinkOptions o;
  o.gnss = true;
  OptimiserLink always(o);
  OptimiserLinkOptions f;
  f.gnss_from_first_fix = true;
  OptimiserLink from_first(f);
  EXPECT_FALSE(from_first.gnssActive());
  const OnlineDrive a = driveOnline(always, true), b = driveOnline(from_first, true);
  EXPECT_TRUE(from_first.gnssActive());
  // The first fix comes after scan 0, before any edge: the same calls, the same poses, bit for bit.
  ASSERT_EQ(a.final_poses.size(), b.final_poses.size());
  for (std::size_t i = 0; i < a.final_poses.size(); ++i)
    EXPECT_EQ(a.final_poses[i].matrix(), b.final_poses[i].matrix()) << i;
  EXPECT_EQ(a.stats.updates, b.stats.updates);
  EXPECT_EQ(a.stats.priors, b.stats.priors);
  EXPECT_EQ(a.stats.first_scan, b.stats.first_scan);
}

TEST(OptimiserLinkGnss, FromTheFirstFixWithoutFixesIsThePlainLink) {
  OptimiserLinkOptions f;
  f.gnss_from_first_fix = true;
  OptimiserLink from_first(f);
  OptimiserLink plain;
  const auto run = [](OptimiserLink& link) {
    // A chain with a loop from its end to its start: optimised at once, as without GNSS.
    const OnlineDrive d = driveOnline(link, false);
    PoseGraphEdge loop;
    loop.kind = PoseGraphEdge::Kind::Loop;
    loop.from = 0;
    loop.to = 40;
    loop.T_from_to = arcAt(0).inverse() * arcAt(40);
    loop.information = Matrix6d::Identity() * 1e4;
    link.addEdge(loop);
    EXPECT_EQ(link.optimiser().stats().requests, 1u) << "the loop asks for an optimisation at once";
    link.waitIdle();
    return link.takeCorrections();
  };
  const auto a = run(from_first), b = run(plain);
  EXPECT_FALSE(from_first.gnssActive());
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].second.matrix(), b[i].second.matrix()) << i;
  EXPECT_FALSE(from_first.gnssStats().first_scan.has_value());
}

}  // namespace suma::pipeline
