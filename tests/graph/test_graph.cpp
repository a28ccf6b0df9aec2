// The pose graph: edge Jacobians against finite differences, exact recovery of a known trajectory,
// noisy graphs, the robust loop kernel, degenerate information, reuse of the symbolic analysis and
// the background optimiser's protocol.
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "random_se3.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/se3.hpp"
#include "suma/graph/background_optimiser.hpp"
#include "suma/graph/edge_residual.hpp"
#include "suma/graph/pose_graph.hpp"

namespace suma::graph {

namespace {

Eigen::Isometry3d makePose(const Eigen::Vector3d& t, double yaw, double pitch, double roll) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  T.linear() =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return T;
}

using test::randomPose;
using test::randomTwist;

// A 3D spiral: radius 10 m, 0.1 rad (1 m) per pose, 5 cm climb per pose, rolling a little.
Eigen::Isometry3d spiralPose(int i) {
  const double a = 0.1 * i;
  return makePose(Eigen::Vector3d(10.0 * std::cos(a), 10.0 * std::sin(a), 0.05 * i), a + M_PI / 2, 0.05,
                  0.1 * std::sin(0.3 * i));
}

// A correlated, full-rank information matrix: Omega = L^T L, L = diag(1/sigma) (I + 0.1 N).
struct Noise {
  Matrix6d L;
  Matrix6d information() const { return L.transpose() * L; }
  // A sample xi ~ N(0, Omega^-1): xi = L^-1 n.
  Vector6d sample(std::mt19937& rng) const {
    std::normal_distribution<double> n(0.0, 1.0);
    Vector6d v;
    for (int k = 0; k < 6; ++k) v[k] = n(rng);
    return L.inverse() * v;
  }
};

Noise makeNoise(std::mt19937& rng, double sigma_t, double sigma_r) {
  std::normal_distribution<double> n(0.0, 1.0);
  Matrix6d M = Matrix6d::Identity();
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) M(r, c) += 0.1 * n(rng);
  }
  Vector6d s;
  s << 1 / sigma_t, 1 / sigma_t, 1 / sigma_t, 1 / sigma_r, 1 / sigma_r, 1 / sigma_r;
  return Noise{s.asDiagonal() * M};
}

struct Problem {
  std::vector<Eigen::Isometry3d> truth;
  std::vector<Eigen::Isometry3d> initial;  // the odometry chain
  std::vector<PoseGraphEdge> edges;        // odometry first, then loops
};

// The spiral with odometry edges i -> i+1 and loop edges i - 63 -> i (one turn back) every
// `loop_every` poses. Measurements are exact (sigma_meas = 0) or noisy with the information's
// statistics; the initial estimate chains the odometry measurements.
Problem spiralProblem(int n, int loop_every, bool noisy, std::uint32_t seed, double sigma_t = 0.01,
                      double sigma_r = 0.002) {
  std::mt19937 rng(seed);
  Problem p;
  for (int i = 0; i < n; ++i) p.truth.push_back(spiralPose(i));
  const auto measure = [&](int a, int b, PoseGraphEdge::Kind kind) {
    const Noise noise = makeNoise(rng, sigma_t, sigma_r);
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(a);
    e.to = static_cast<std::uint32_t>(b);
    e.kind = kind;
    const Eigen::Isometry3d Z = p.truth[a].inverse() * p.truth[b];
    e.T_from_to = noisy ? se3Exp(noise.sample(rng)) * Z : Z;
    e.information = noise.information();
    p.edges.push_back(e);
  };
  for (int i = 0; i + 1 < n; ++i) measure(i, i + 1, PoseGraphEdge::Kind::Odometry);
  for (int i = 63; i < n; i += loop_every) measure(i - 63, i, PoseGraphEdge::Kind::Loop);
  p.initial.push_back(p.truth[0]);
  for (int i = 0; i + 1 < n; ++i)
    p.initial.push_back(orthonormalised(p.initial.back() * p.edges[i].T_from_to));
  return p;
}

PoseGraph buildGraph(const Problem& p, const std::vector<Eigen::Isometry3d>& initial) {
  PoseGraph g;
  for (std::size_t i = 0; i < initial.size(); ++i) g.addPose(static_cast<std::uint32_t>(i), initial[i]);
  for (const PoseGraphEdge& e : p.edges) g.addEdge(e);
  return g;
}

struct Errors {
  double max_t = 0.0, max_r = 0.0, rms_t = 0.0;
};

Errors errorsOf(const std::vector<Eigen::Isometry3d>& truth, const std::vector<Eigen::Isometry3d>& est) {
  Errors e;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double dt = (truth[i].translation() - est[i].translation()).norm();
    const double dr = so3Log(truth[i].linear().transpose() * est[i].linear()).norm();
    e.max_t = std::max(e.max_t, dt);
    e.max_r = std::max(e.max_r, dr);
    e.rms_t += dt * dt;
  }
  e.rms_t = std::sqrt(e.rms_t / static_cast<double>(truth.size()));
  return e;
}

std::vector<Eigen::Isometry3d> posesOf(const PoseGraph& g) {
  std::vector<Eigen::Isometry3d> out;
  for (const auto& [id, T] : g.poses()) out.push_back(T);
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1. The edge Jacobians (the SE(3) toolkit itself is tested in tests/core/test_se3.cpp).

// The edge Jacobians (right perturbation T <- T exp(d) of each pose) against central differences,
// for random poses and measurements: consistent ones (small residual), and arbitrary ones (residual
// rotations up to ~2 rad). Step 1e-6, tolerance 1e-6 (entries are up to ~10: lever arms of 10 m).
TEST(EdgeResidual, JacobiansMatchCentralFiniteDifferences) {
  std::mt19937 rng(4);
  const double h = 1e-6;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d Tf = randomPose(rng, 10.0, 1.5), Tt = randomPose(rng, 10.0, 1.5);
    const Eigen::Isometry3d Z =
        trial % 2 == 0 ? se3Exp(randomTwist(rng, 0.05, 0.01)) * Tf.inverse() * Tt : randomPose(rng, 3.0, 1.0);
    Matrix6d Jf, Jt;
    const Vector6d r = edgeResidual(Tf, Tt, Z, &Jf, &Jt);
    // r is Log(T_from^-1 T_to Z^-1): the prediction equals exp(r) Z.
    EXPECT_LT(((se3Exp(r) * Z).matrix() - (Tf.inverse() * Tt).matrix()).norm(), 1e-12);
    Matrix6d fd_f, fd_t;
    for (int k = 0; k < 6; ++k) {
      Vector6d d = Vector6d::Zero();
      d[k] = h;
      fd_f.col(k) = (edgeResidual(Tf * se3Exp(d), Tt, Z) - edgeResidual(Tf * se3Exp(-d), Tt, Z)) / (2 * h);
      fd_t.col(k) = (edgeResidual(Tf, Tt * se3Exp(d), Z) - edgeResidual(Tf, Tt * se3Exp(-d), Z)) / (2 * h);
    }
    EXPECT_LT((fd_f - Jf).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\n" << fd_f << "\n\n" << Jf;
    EXPECT_LT((fd_t - Jt).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial << "\n" << fd_t << "\n\n" << Jt;
  }
}

// ---------------------------------------------------------------------------------------------
// 2. Exact measurements: the truth is the unique zero-cost solution and must come back.

TEST(PoseGraph, RecoversTheTruthFromExactMeasurements) {
  // 200 poses, loops every 5 poses; information 1e4 .. 1e8-ish, correlated.
  Problem p = spiralProblem(200, 5, /*noisy=*/false, 11, 1e-4, 1e-3);
  // Perturb the initial guess: an accumulated drift (0.01 rad and 5 cm per step, random walk) on
  // top of the exact odometry chain.
  std::mt19937 rng(12);
  std::vector<Eigen::Isometry3d> initial{p.truth[0]};
  for (int i = 1; i < 200; ++i) {
    initial.push_back(
        orthonormalised(initial.back() * p.edges[i - 1].T_from_to * randomPose(rng, 0.05, 0.01)));
  }
  const Errors before = errorsOf(p.truth, initial);
  ASSERT_GT(before.max_t, 1.0);  // the perturbation is real
  PoseGraph g = buildGraph(p, initial);
  OptimiseOptions o;
  o.max_iterations = 50;
  const OptimiseResult r = g.optimise(o);
  EXPECT_TRUE(r.converged) << toString(r.stop);
  const Errors after = errorsOf(p.truth, posesOf(g));
  EXPECT_LT(after.max_t, 1e-9) << "iterations " << r.iterations << ", " << toString(r.stop);
  EXPECT_LT(after.max_r, 1e-9);
  EXPECT_LT(r.final_cost, 1e-12 * r.initial_cost);
  EXPECT_TRUE(g.pose(0).isApprox(p.truth[0], 0.0));  // the gauge did not move
  // Every (true) loop keeps its full weight.
  ASSERT_EQ(r.loop_weights.size(), p.edges.size() - 199);
  for (const double w : r.loop_weights) EXPECT_DOUBLE_EQ(w, 1.0);
}

// ---------------------------------------------------------------------------------------------
// 3. Noisy measurements with drift: loop closures pull the trajectory back.

TEST(PoseGraph, NoisyDriftIsReducedTenfold) {
  // 400 poses (6 turns), sigma 1 cm / 2 mrad per edge, a loop every 4 poses.
  const Problem p = spiralProblem(400, 4, /*noisy=*/true, 21);
  PoseGraph g = buildGraph(p, p.initial);
  OptimiseOptions o;
  o.loop_kernel = Robust::None;  // the statistics below are those of plain least squares
  const OptimiseResult r = g.optimise(o);
  EXPECT_TRUE(r.converged) << toString(r.stop);
  const Errors before = errorsOf(p.truth, p.initial), after = errorsOf(p.truth, posesOf(g));
  EXPECT_GT(before.rms_t, 0.5);
  EXPECT_LT(after.rms_t, 0.1 * before.rms_t) << "before " << before.rms_t << " after " << after.rms_t;
  // At the optimum the cost is a chi-square with (6 edges - 6 free poses) degrees of freedom.
  const double dof = 6.0 * static_cast<double>(p.edges.size()) - 6.0 * 399.0;
  EXPECT_GT(r.final_cost, 0.7 * dof);
  EXPECT_LT(r.final_cost, 1.3 * dof);
  // Continuing does not find a lower cost (a local minimum was reached).
  const OptimiseResult again = g.optimise(o);
  EXPECT_GT(again.final_cost, r.final_cost * (1.0 - 1e-5));
  // The default kernel (DCS, phi 20) keeps these true loops: the same solution, to 1 mm.
  PoseGraph robust = buildGraph(p, p.initial);
  const OptimiseResult rd = robust.optimise();
  EXPECT_TRUE(rd.converged) << toString(rd.stop);
  const Errors diff = errorsOf(posesOf(g), posesOf(robust));
  EXPECT_LT(diff.max_t, 1e-3);
  for (const double w : rd.loop_weights) EXPECT_GT(w, 0.5);
}

// ---------------------------------------------------------------------------------------------
// 4. One false loop: DCS rejects it; plain least squares bends the map.

TEST(PoseGraph, DcsRejectsAFalseLoop) {
  // Noisy graph whose noise matches its information, so that true loops have chi2 ~ 6.
  const Problem p = spiralProblem(300, 3, /*noisy=*/true, 31, 0.01, 0.002);
  OptimiseOptions dcs;  // the defaults: DCS, phi 20, annealed from least squares
  ASSERT_EQ(dcs.loop_kernel, Robust::DCS);
  dcs.max_iterations = 100;

  PoseGraph clean = buildGraph(p, p.initial);
  const OptimiseResult rc = clean.optimise(dcs);
  ASSERT_TRUE(rc.converged) << toString(rc.stop);
  const std::vector<Eigen::Isometry3d> reference = posesOf(clean);

  // The false loop: claims pose 250 sits 4 m beside pose 60 (they are ~190 m of path apart),
  // with a confident information.
  PoseGraphEdge bad;
  bad.from = 60;
  bad.to = 250;
  bad.kind = PoseGraphEdge::Kind::Loop;
  bad.T_from_to = makePose(Eigen::Vector3d(0.0, 4.0, 0.0), 0.3, 0.0, 0.0);
  std::mt19937 rng(32);
  bad.information = makeNoise(rng, 0.01, 0.002).information();

  PoseGraph robust = buildGraph(p, p.initial);
  robust.addEdge(bad);
  const OptimiseResult rr = robust.optimise(dcs);
  EXPECT_TRUE(rr.converged) << toString(rr.stop);
  ASSERT_FALSE(rr.loop_weights.empty());
  EXPECT_LT(rr.loop_weights.back(), 0.1);
  EXPECT_EQ(robust.loopWeight(robust.numEdges() - 1), rr.loop_weights.back());
  const Errors dev = errorsOf(reference, posesOf(robust));
  EXPECT_LT(dev.max_t, 0.02) << "max deviation from the no-false-loop solution";
  EXPECT_LT(dev.max_r, 0.002);
  // The true loops stay trusted (most of them fully).
  std::size_t trusted = 0;
  for (std::size_t k = 0; k + 1 < rr.loop_weights.size(); ++k) trusted += rr.loop_weights[k] > 0.5 ? 1 : 0;
  EXPECT_GT(trusted, 9 * (rr.loop_weights.size() - 1) / 10);

  // Without a robust kernel the same edge bends the map by far more than that tolerance.
  OptimiseOptions none = dcs;
  none.loop_kernel = Robust::None;
  PoseGraph plain = buildGraph(p, p.initial);
  plain.addEdge(bad);
  const OptimiseResult rp = plain.optimise(none);
  EXPECT_EQ(rp.loop_weights.back(), 1.0);
  const Errors bent = errorsOf(reference, posesOf(plain));
  EXPECT_GT(bent.max_t, 0.2) << "the false loop should bend a non-robust solution";
}

TEST(PoseGraph, CauchyKernelAlsoDownweightsTheFalseLoop) {
  const Problem p = spiralProblem(200, 3, /*noisy=*/true, 41);
  PoseGraph g = buildGraph(p, p.initial);
  PoseGraphEdge bad;
  bad.from = 20;
  bad.to = 180;
  bad.kind = PoseGraphEdge::Kind::Loop;
  bad.T_from_to = makePose(Eigen::Vector3d(3.0, 0.0, 0.0), 0.0, 0.0, 0.0);
  bad.information = Matrix6d::Identity() * 1e4;
  g.addEdge(bad);
  OptimiseOptions o;
  o.loop_kernel = Robust::Cauchy;
  o.cauchy_c = 3.0;
  o.max_iterations = 100;
  const OptimiseResult r = g.optimise(o);
  EXPECT_LT(r.loop_weights.back(), 0.01);
}

// ---------------------------------------------------------------------------------------------
// 5. Degenerate information and invalid input.

TEST(PoseGraph, ZeroAndRankDeficientInformationDoNotBreakTheSolve) {
  // A 20-pose chain; the odometry edge 9 -> 10 has zero information (lost tracking) and every other
  // odometry edge knows nothing about x (a featureless corridor).
  std::vector<Eigen::Isometry3d> truth;
  for (int i = 0; i < 20; ++i)
    truth.push_back(makePose(Eigen::Vector3d(i, 0.1 * i, 0.0), 0.05 * i, 0.0, 0.0));
  PoseGraph g;
  std::mt19937 rng(51);
  for (int i = 0; i < 20; ++i)
    g.addPose(static_cast<std::uint32_t>(i), truth[i] * randomPose(rng, 0.1, 0.02));
  g.addPose(0, truth[0]);  // re-adding replaces the estimate
  Matrix6d corridor = Matrix6d::Identity() * 1e6;
  corridor(0, 0) = 0.0;
  for (int i = 0; i + 1 < 20; ++i) {
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(i);
    e.to = static_cast<std::uint32_t>(i + 1);
    e.T_from_to = truth[i].inverse() * truth[i + 1];
    e.information = i == 9 ? Matrix6d::Zero() : corridor;
    g.addEdge(e);
  }
  OptimiseOptions o;
  o.max_iterations = 50;
  const OptimiseResult r = g.optimise(o);
  EXPECT_TRUE(r.converged) << toString(r.stop);
  EXPECT_LT(r.final_cost, 1e-12);
  for (const auto& [id, T] : g.poses()) EXPECT_TRUE(T.matrix().allFinite()) << id;
  // What the edges do determine is recovered exactly: y, z and rotation of each relative pose (x
  // along the corridor, and where the second half sits, stay unconstrained).
  for (int i = 0; i + 1 < 20; ++i) {
    if (i == 9) continue;
    const Vector6d res =
        edgeResidual(g.pose(static_cast<std::uint32_t>(i)), g.pose(static_cast<std::uint32_t>(i + 1)),
                     truth[i].inverse() * truth[i + 1]);
    EXPECT_LT(res.tail<5>().cwiseAbs().maxCoeff(), 1e-9) << i;
  }
}

TEST(PoseGraph, RejectsInvalidInputNamingTheIds) {
  PoseGraph g;
  g.addPose(3, Eigen::Isometry3d::Identity());
  g.addPose(5, Eigen::Isometry3d::Identity());
  PoseGraphEdge e;
  e.from = 3;
  e.to = 7;
  try {
    g.addEdge(e);
    FAIL() << "expected suma::Error";
  } catch (const suma::Error& err) {
    EXPECT_NE(std::string(err.what()).find("3 -> 7"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("unknown pose 7"), std::string::npos) << err.what();
  }
  e.to = 5;
  e.information(0, 1) = 5.0;  // not symmetric
  EXPECT_THROW(g.addEdge(e), suma::Error);
  e.information = Matrix6d::Identity();
  e.information(2, 2) = std::nan("");
  EXPECT_THROW(g.addEdge(e), suma::Error);
  e.information = -Matrix6d::Identity();  // negative definite
  EXPECT_THROW(g.addEdge(e), suma::Error);
  e.information = Matrix6d::Identity();
  e.information(5, 5) = -0.5;  // indefinite
  EXPECT_THROW(g.addEdge(e), suma::Error);
  e.information = Matrix6d::Identity();
  e.T_from_to.linear() *= 2.0;  // not a rotation
  EXPECT_THROW(g.addEdge(e), suma::Error);
  e.T_from_to = Eigen::Isometry3d::Identity();
  e.to = 3;  // a self-loop
  EXPECT_THROW(g.addEdge(e), suma::Error);
  EXPECT_EQ(g.numEdges(), 0u);
  e.to = 5;
  g.addEdge(e);
  EXPECT_EQ(g.numEdges(), 1u);
  // Rounding below zero along a degenerate direction (float sums of J^T W J) is accepted and
  // clamped to a positive semi-definite information.
  e.information = Matrix6d::Identity() * 1e6;
  e.information(0, 0) = -1e-3;
  g.addEdge(e);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix6d>(g.edges().back().information).eigenvalues().minCoeff(),
            -1e-9);
  EXPECT_EQ(g.numEdges(), 2u);
  EXPECT_THROW(g.pose(4), suma::Error);
  EXPECT_THROW(g.setFixed(4), suma::Error);
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(g.addPose(8, nan_pose), suma::Error);
  OptimiseOptions bad;
  bad.max_iterations = -1;
  EXPECT_THROW(g.optimise(bad), suma::Error);
}

TEST(PoseGraph, FixedPosesStayAndNonContiguousIdsWork) {
  // Ids 10, 20, ..., 100 (not contiguous, not inserted in order); poses 10 and 60 fixed.
  Problem p = spiralProblem(10, 100, false, 61);
  PoseGraph g;
  std::mt19937 rng(62);
  const auto idOf = [](std::size_t i) { return static_cast<std::uint32_t>(10 * (i + 1)); };
  for (int i = 9; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    g.addPose(idOf(k), i == 0 || i == 5 ? p.truth[k] : p.truth[k] * randomPose(rng, 0.2, 0.05));
  }
  g.setFixed(60);
  for (PoseGraphEdge e : p.edges) {
    e.from = idOf(e.from);
    e.to = idOf(e.to);
    g.addEdge(e);
  }
  const Eigen::Isometry3d fixed60 = g.pose(60);
  const OptimiseResult r = g.optimise();
  EXPECT_TRUE(r.converged) << toString(r.stop);
  EXPECT_TRUE(g.pose(60).isApprox(fixed60, 0.0));
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_LT((g.pose(idOf(i)).translation() - p.truth[i].translation()).norm(), 1e-9) << idOf(i);
  }
}

// ---------------------------------------------------------------------------------------------
// 7. The symbolic analysis is done once per structure.

TEST(PoseGraph, ReusesTheSymbolicAnalysisWhileTheStructureIsUnchanged) {
  const Problem p = spiralProblem(150, 5, true, 71);
  PoseGraph g = buildGraph(p, p.initial);
  const OptimiseResult r1 = g.optimise();
  EXPECT_TRUE(r1.analysed);
  EXPECT_EQ(g.analysisCount(), 1u);
  // New initial estimates, same structure: reused, and the solve is still right.
  for (std::size_t i = 0; i < p.initial.size(); ++i) g.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  const OptimiseResult r2 = g.optimise();
  EXPECT_FALSE(r2.analysed);
  EXPECT_EQ(r2.analyse_ms, 0.0);
  EXPECT_EQ(g.analysisCount(), 1u);
  EXPECT_NEAR(r2.final_cost, r1.final_cost, 1e-6 * r1.final_cost);
  // A second edge between poses already connected: same structure.
  PoseGraphEdge dup = p.edges[10];
  g.addEdge(dup);
  EXPECT_FALSE(g.optimise().analysed);
  // A loop between poses not connected before changes it.
  PoseGraphEdge loop = p.edges[20];
  loop.from = 5;  // (not 0: the gauge is not a variable, so its edges add no off-diagonal block)
  loop.to = 140;
  loop.kind = PoseGraphEdge::Kind::Loop;
  loop.T_from_to = p.truth[5].inverse() * p.truth[140];
  g.addEdge(loop);
  EXPECT_TRUE(g.optimise().analysed);
  EXPECT_EQ(g.analysisCount(), 2u);
  // So does a new pose.
  g.addPose(150, p.truth[149] * p.edges[0].T_from_to);
  PoseGraphEdge odo = p.edges[0];
  odo.from = 149;
  odo.to = 150;
  g.addEdge(odo);
  EXPECT_TRUE(g.optimise().analysed);
  EXPECT_FALSE(g.optimise().analysed);
  EXPECT_EQ(g.analysisCount(), 3u);
  // A copy starts without the cached analysis but keeps poses and edges.
  PoseGraph copy = g;
  EXPECT_EQ(copy.numPoses(), g.numPoses());
  EXPECT_EQ(copy.numEdges(), g.numEdges());
  EXPECT_TRUE(copy.optimise().analysed);
}

// ---------------------------------------------------------------------------------------------
// 6. The background optimiser.

TEST(BackgroundOptimiser, CorrectsEveryPoseAndCarriesLaterOnesAlong) {
  const Problem p = spiralProblem(200, 5, true, 81);
  BackgroundOptimiser bg;
  for (std::size_t i = 0; i < 150; ++i) bg.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  std::size_t edges_in = 0;
  for (const PoseGraphEdge& e : p.edges) {
    if (e.from < 150 && e.to < 150) {
      bg.addEdge(e);
      ++edges_in;
    }
  }
  EXPECT_TRUE(bg.takeCorrections().empty());  // nothing optimised yet
  bg.requestOptimisation();
  bg.waitIdle();
  // Poses 150..199 arrive after the snapshot, in the caller's (uncorrected) frame.
  for (std::size_t i = 150; i < 200; ++i) bg.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  const auto corr = bg.takeCorrections();
  ASSERT_EQ(corr.size(), 200u);
  EXPECT_TRUE(bg.takeCorrections().empty());  // one result, taken once

  // The snapshot part is what a PoseGraph optimising the same data gives.
  PoseGraph ref;
  for (std::size_t i = 0; i < 150; ++i) ref.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  for (const PoseGraphEdge& e : p.edges) {
    if (e.from < 150 && e.to < 150) ref.addEdge(e);
  }
  ref.optimise();
  for (std::size_t i = 0; i < 150; ++i) {
    EXPECT_EQ(corr[i].first, i);
    EXPECT_LT((corr[i].second.matrix() - ref.pose(static_cast<std::uint32_t>(i)).matrix()).norm(), 1e-9) << i;
  }
  // The later ones: T_corr(k) = T_opt(149) T_init(149)^-1 T_init(k).
  const Eigen::Isometry3d carry = ref.pose(149) * p.initial[149].inverse();
  for (std::size_t k = 150; k < 200; ++k) {
    EXPECT_EQ(corr[k].first, k);
    EXPECT_LT((corr[k].second.matrix() - (carry * p.initial[k]).matrix()).norm(), 1e-9) << k;
  }
  // The correction helped: the optimised part is closer to the truth than the odometry.
  std::vector<Eigen::Isometry3d> truth150(p.truth.begin(), p.truth.begin() + 150), init150, corr150;
  for (std::size_t i = 0; i < 150; ++i) {
    init150.push_back(p.initial[i]);
    corr150.push_back(corr[i].second);
  }
  EXPECT_LT(errorsOf(truth150, corr150).rms_t, 0.5 * errorsOf(truth150, init150).rms_t);

  // The rest of the edges; the next optimisation starts from the corrected estimates.
  for (const PoseGraphEdge& e : p.edges) {
    if (e.from >= 150 || e.to >= 150) bg.addEdge(e);
  }
  EXPECT_EQ(bg.numEdges(), p.edges.size());
  bg.requestOptimisation();
  bg.waitIdle();
  const std::optional<OptimiseResult> last = bg.lastResult();
  ASSERT_TRUE(last.has_value());
  // It started from the corrected estimates (the first correction), not from the odometry.
  std::vector<Eigen::Isometry3d> corrected;
  for (const auto& [id, T] : corr) corrected.push_back(T);
  EXPECT_NEAR(last->initial_cost, buildGraph(p, corrected).cost(), 1e-9 * last->initial_cost);
  EXPECT_GT(std::abs(last->initial_cost - buildGraph(p, p.initial).cost()), 1e-3 * last->initial_cost);
  const auto corr2 = bg.takeCorrections();
  ASSERT_EQ(corr2.size(), 200u);
  const BackgroundStats st = bg.stats();
  EXPECT_EQ(st.requests, 2u);
  EXPECT_EQ(st.optimisations, 2u);
  EXPECT_GT(st.total_ms, 0.0);
  EXPECT_TRUE(bg.takeCorrections().empty());
  EXPECT_TRUE(last->analysed);  // new poses: a new structure
  // Nothing new: the worker's graph keeps its symbolic analysis.
  bg.requestOptimisation();
  bg.waitIdle();
  EXPECT_FALSE(bg.lastResult()->analysed);
  EXPECT_EQ(bg.takeCorrections().size(), 200u);
}

TEST(BackgroundOptimiser, RejectsBadEdgesAtOnce) {
  BackgroundOptimiser bg;
  bg.addPose(0, Eigen::Isometry3d::Identity());
  PoseGraphEdge e;
  e.from = 0;
  e.to = 1;
  EXPECT_THROW(bg.addEdge(e), suma::Error);
  bg.addPose(1, Eigen::Isometry3d::Identity());
  bg.addEdge(e);
  EXPECT_EQ(bg.numEdges(), 1u);
}

TEST(BackgroundOptimiser, WorkerErrorsSurfaceOnceAndItKeepsWorking) {
  const Problem p = spiralProblem(80, 5, true, 91);
  BackgroundOptimiser bg;
  for (std::size_t i = 0; i < p.initial.size(); ++i) bg.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  for (const PoseGraphEdge& e : p.edges) bg.addEdge(e);
  OptimiseOptions bad;
  bad.dcs_phi = -1.0;  // rejected by optimise(), on the worker thread
  bg.setOptions(bad);
  bg.requestOptimisation();
  EXPECT_THROW(bg.waitIdle(), suma::Error);
  bg.waitIdle();  // reported once
  // takeCorrections() reports it too.
  bg.requestOptimisation();
  bool thrown = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!thrown && std::chrono::steady_clock::now() < deadline) {
    try {
      bg.takeCorrections();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } catch (const suma::Error&) {
      thrown = true;
    }
  }
  EXPECT_TRUE(thrown);
  bg.setOptions(OptimiseOptions{});
  bg.requestOptimisation();
  bg.waitIdle();
  EXPECT_EQ(bg.takeCorrections().size(), p.initial.size());
  EXPECT_EQ(bg.stats().optimisations, 1u);
}

// A gate that the worker's optimisation hook waits at: the test holds an optimisation in progress
// until it opens the gate or the optimisation is cancelled. The wait ends after 60 s at the latest,
// so that a broken protocol fails the assertions below instead of hanging.
class Gate {
 public:
  // The hook: counts the optimisations started, then waits.
  void hold(const std::atomic<bool>& cancel) {
    std::unique_lock<std::mutex> lock(mutex_);
    ++entered_;
    inside_ = true;
    changed_.notify_all();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!open_ && !cancel.load() && std::chrono::steady_clock::now() < deadline) {
      changed_.wait_for(lock, std::chrono::milliseconds(1));
    }
    released_by_cancel_ = !open_ && cancel.load();
    inside_ = false;
  }
  bool waitUntilEntered(int n) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(60), [&] { return entered_ >= n; });
  }
  void open() {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }
  int entered() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entered_;
  }
  bool inside() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return inside_;
  }
  bool releasedByCancel() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return released_by_cancel_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  int entered_ = 0;
  bool inside_ = false, open_ = false, released_by_cancel_ = false;
};

// The worker is held inside an optimisation (its hook blocks on the gate) while the caller feeds 20
// poses, edges and requests: every call returns while the optimisation is still in progress, so
// none of them waited for it. Then the requests made while busy run exactly once more.
TEST(BackgroundOptimiser, FeedingNeverWaitsForAnOptimisation) {
  const Problem p = spiralProblem(200, 2, true, 101);
  Gate gate;
  BackgroundOptimiser bg(OptimiseOptions{}, [&](const std::atomic<bool>& cancel) { gate.hold(cancel); });
  for (std::size_t i = 0; i < p.initial.size(); ++i) bg.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
  for (const PoseGraphEdge& e : p.edges) bg.addEdge(e);
  bg.requestOptimisation();
  ASSERT_TRUE(gate.waitUntilEntered(1));  // the worker took its snapshot and is optimising
  for (std::uint32_t i = 200; i < 220; ++i) {
    bg.addPose(i, p.initial.back());
    PoseGraphEdge e = p.edges[0];
    e.from = i - 1;
    e.to = i;
    bg.addEdge(e);
    bg.requestOptimisation();  // while busy: runs once more afterwards
  }
  EXPECT_TRUE(bg.takeCorrections().empty());  // nothing published yet, and it did not wait either
  EXPECT_TRUE(gate.inside()) << "a call waited for the optimisation to end";
  EXPECT_EQ(gate.entered(), 1);
  EXPECT_EQ(bg.stats().optimisations, 0u);
  EXPECT_EQ(bg.numPoses(), 220u);
  EXPECT_EQ(bg.numEdges(), p.edges.size() + 20);
  gate.open();
  bg.waitIdle();
  const BackgroundStats st = bg.stats();
  EXPECT_EQ(st.requests, 21u);
  EXPECT_EQ(st.optimisations, 2u);  // the 20 requests made during the first ran once, after it
  EXPECT_EQ(gate.entered(), 2);
  EXPECT_EQ(bg.takeCorrections().size(), 220u);
}

// The destructor with an optimisation in progress and a request pending: it cancels the running one
// (the hook sees the cancel flag, not the gate, release it) and returns without running the pending
// one (counted by the hook).
TEST(BackgroundOptimiser, DestructorWithPendingRequestsReturns) {
  const Problem p = spiralProblem(200, 2, true, 111);
  Gate gate;  // never opened
  {
    BackgroundOptimiser bg(OptimiseOptions{}, [&](const std::atomic<bool>& cancel) { gate.hold(cancel); });
    for (std::size_t i = 0; i < p.initial.size(); ++i)
      bg.addPose(static_cast<std::uint32_t>(i), p.initial[i]);
    for (const PoseGraphEdge& e : p.edges) bg.addEdge(e);
    bg.requestOptimisation();
    ASSERT_TRUE(gate.waitUntilEntered(1));
    bg.requestOptimisation();
    bg.requestOptimisation();
    EXPECT_EQ(bg.stats().requests, 3u);
    EXPECT_EQ(bg.stats().optimisations, 0u);
  }
  EXPECT_TRUE(gate.releasedByCancel()) << "the destructor did not cancel the optimisation in progress";
  EXPECT_EQ(gate.entered(), 1) << "the destructor ran a pending request";
  int idle_runs = 0;
  {
    BackgroundOptimiser idle(OptimiseOptions{}, [&](const std::atomic<bool>&) { ++idle_runs; });
  }
  EXPECT_EQ(idle_runs, 0);  // never asked anything: nothing ran
}

}  // namespace suma::graph
