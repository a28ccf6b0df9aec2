// suma bench graph: the pose-graph optimiser on a synthetic drive. A car drives a random route on a
// grid of city blocks (1 m between poses, rounded corners, gentle hills), so that it revisits
// streets; odometry edges carry the noise their information says, loop edges join revisits. The
// optimiser starts from the chained odometry and is checked against the ground truth.
#include "bench_graph.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "suma/core/se3.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/graph/pose_graph.hpp"
#include "suma/graph/version.hpp"

namespace suma::cli {

namespace {

struct GraphBenchSetup {
  int poses = 10000;
  int loops = 500;
  int outliers = 0;
  std::uint32_t seed = 1;
  double block_m = 100.0;  // street spacing
  int grid = 5;            // intersections per side
  double corner_m = 6.0;   // corner radius
  double odo_sigma_t = 0.02, odo_sigma_r = 1e-3;
  double loop_sigma_t = 0.05, loop_sigma_r = 2e-3;
};

// Positions along a random grid route, 1 m apart.
std::vector<Eigen::Vector3d> driveRoute(const GraphBenchSetup& s, std::mt19937& rng) {
  // Intersections visited: a random walk on the grid, never turning back.
  std::vector<Eigen::Vector2d> corners;
  int ix = s.grid / 2, iy = s.grid / 2, dir = 0;  // dir: 0 +x, 1 +y, 2 -x, 3 -y
  const int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
  const double needed = 1.1 * static_cast<double>(s.poses) + 3.0 * s.block_m;  // corners cut a little
  corners.emplace_back(ix * s.block_m, iy * s.block_m);
  for (double length = 0.0; length < needed; length += s.block_m) {
    std::vector<int> options;
    for (const int turn : {0, 1, 3}) {
      const int d = (dir + turn) % 4;
      const int nx = ix + dx[d], ny = iy + dy[d];
      if (nx >= 0 && ny >= 0 && nx < s.grid && ny < s.grid) options.push_back(d);
    }
    dir = options[std::uniform_int_distribution<std::size_t>(0, options.size() - 1)(rng)];
    ix += dx[dir];
    iy += dy[dir];
    corners.emplace_back(ix * s.block_m, iy * s.block_m);
  }
  // Sample the polyline at 1 m, with each corner replaced by a circular arc of radius corner_m.
  std::vector<Eigen::Vector2d> dense;
  double carry = 0.0;  // arc length since the last sample
  dense.push_back(corners[0]);
  const auto emitLine = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double len = (b - a).norm();
    double t = 1.0 - carry;
    for (; t <= len; t += 1.0) dense.push_back(a + (b - a) * (t / len));
    carry = len - (t - 1.0);
  };
  const auto emitArc = [&](const Eigen::Vector2d& c, double r, double a0, double da) {
    const double len = r * std::abs(da);
    double t = 1.0 - carry;
    for (; t <= len; t += 1.0) {
      const double a = a0 + da * (t / len);
      dense.emplace_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    carry = len - (t - 1.0);
  };
  Eigen::Vector2d start = corners[0];
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    const Eigen::Vector2d p = corners[k];
    const Eigen::Vector2d d1 = (p - corners[k - 1]).normalized(), d2 = (corners[k + 1] - p).normalized();
    const double cross = d1.x() * d2.y() - d1.y() * d2.x();
    if (std::abs(cross) < 0.5) {  // straight on
      continue;
    }
    const double r = s.corner_m;
    const Eigen::Vector2d a = p - r * d1, c = a + r * d2;  // 90 degree turn: centre offset along d2
    emitLine(start, a);
    const Eigen::Vector2d from_c = a - c;
    emitArc(c, r, std::atan2(from_c.y(), from_c.x()), cross > 0 ? M_PI / 2 : -M_PI / 2);
    start = p + r * d2;
  }
  emitLine(start, corners.back());
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < s.poses; ++i) {
    const Eigen::Vector2d q = dense[static_cast<std::size_t>(i)];
    const double z = 3.0 * std::sin(q.x() / 170.0) * std::cos(q.y() / 230.0);  // hills
    out.emplace_back(q.x(), q.y(), z);
  }
  return out;
}

// Poses looking along the route (x forward, z up), with a little roll.
std::vector<Eigen::Isometry3d> drivePoses(const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Isometry3d> T(p.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(p.size() - 1, i + 1);
    const Eigen::Vector3d fwd = (p[b] - p[a]).normalized();
    const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(fwd).normalized();
    Eigen::Matrix3d R;
    R.col(0) = fwd;
    R.col(1) = left;
    R.col(2) = fwd.cross(left);
    const double roll = 0.01 * std::sin(static_cast<double>(i) / 37.0);
    T[i].linear() = R * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T[i].translation() = p[i];
  }
  return T;
}

Matrix6d diagonalInformation(double sigma_t, double sigma_r) {
  Vector6d d;
  d << 1 / (sigma_t * sigma_t), 1 / (sigma_t * sigma_t), 1 / (sigma_t * sigma_t), 1 / (sigma_r * sigma_r),
      1 / (sigma_r * sigma_r), 1 / (sigma_r * sigma_r);
  return d.asDiagonal();
}

// A measurement of `Z_true` with noise exp(xi) Z, xi ~ N(0, diag(sigma^2)).
Eigen::Isometry3d noisy(const Eigen::Isometry3d& Z_true, double sigma_t, double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int k = 0; k < 3; ++k) xi[k] = sigma_t * n(rng);
  for (int k = 3; k < 6; ++k) xi[k] = sigma_r * n(rng);
  return se3Exp(xi) * Z_true;
}

struct ErrorStats {
  double rms_t = 0.0, max_t = 0.0, rms_r = 0.0;
};

ErrorStats errorsAgainst(const std::vector<Eigen::Isometry3d>& truth, const graph::PoseGraph& g) {
  ErrorStats e;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Isometry3d& T = g.pose(static_cast<std::uint32_t>(i));
    const double dt = (T.translation() - truth[i].translation()).norm();
    const double dr = so3Log(truth[i].linear().transpose() * T.linear()).norm();
    e.rms_t += dt * dt;
    e.rms_r += dr * dr;
    e.max_t = std::max(e.max_t, dt);
  }
  e.rms_t = std::sqrt(e.rms_t / static_cast<double>(truth.size()));
  e.rms_r = std::sqrt(e.rms_r / static_cast<double>(truth.size()));
  return e;
}

struct GraphBenchOptions {
  GraphBenchSetup setup;
  graph::OptimiseOptions optimise;
};

GraphBenchOptions parseOptions(const Args& args) {
  if (args.positionals().size() != 1) throw UsageError("expected: suma bench graph [options]");
  GraphBenchOptions o;
  GraphBenchSetup& s = o.setup;
  s.poses = args.intValue("--poses", s.poses);
  s.loops = args.intValue("--loops", s.loops);
  s.outliers = args.intValue("--outliers", s.outliers);
  const int seed = args.intValue("--seed", 1);
  if (s.poses < 2 || s.loops < 0 || s.outliers < 0 || seed < 0) {
    throw UsageError("--poses must be >= 2; --loops, --outliers and --seed >= 0");
  }
  s.seed = static_cast<std::uint32_t>(seed);
  graph::OptimiseOptions& options = o.optimise;
  options.max_iterations = args.intValue("--iterations", options.max_iterations);
  options.verbose = args.flag("--verbose");
  const std::string kernel = args.value("--kernel", "dcs");
  if (kernel == "dcs") {
    options.loop_kernel = graph::Robust::DCS;
  } else if (kernel == "cauchy") {
    options.loop_kernel = graph::Robust::Cauchy;
  } else if (kernel == "none") {
    options.loop_kernel = graph::Robust::None;
  } else {
    throw UsageError("--kernel: expected dcs, cauchy or none, got '" + kernel + "'");
  }
  options.dcs_phi = args.doubleValue("--phi", options.dcs_phi);
  options.cauchy_c = args.doubleValue("--cauchy", options.cauchy_c);
  options.anneal_factor = args.doubleValue("--anneal", options.anneal_factor);
  return o;
}

// The synthetic drive: ground truth and the edges, odometry first, then true loops, then false ones.
struct GraphBenchProblem {
  std::vector<Eigen::Isometry3d> truth;
  std::vector<PoseGraphEdge> edges;
  std::size_t loops = 0;  // true loops
};

PoseGraphEdge measuredEdge(const std::vector<Eigen::Isometry3d>& truth, std::size_t i, std::size_t j,
                           PoseGraphEdge::Kind kind, double sigma_t, double sigma_r, std::mt19937& rng) {
  PoseGraphEdge e;
  e.from = static_cast<std::uint32_t>(i);
  e.to = static_cast<std::uint32_t>(j);
  e.kind = kind;
  e.T_from_to = noisy(truth[i].inverse() * truth[j], sigma_t, sigma_r, rng);
  e.information = diagonalInformation(sigma_t, sigma_r);
  return e;
}

// Revisits: for each pose, an earlier pose (at least 300 poses before) within 2 m, found with a
// 2 m grid hash; `count` of them are drawn, in the order of the later pose.
std::vector<std::pair<std::size_t, std::size_t>> drawRevisits(const std::vector<Eigen::Isometry3d>& truth,
                                                              int count, std::mt19937& rng) {
  std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
  std::vector<std::pair<std::size_t, std::size_t>> revisits;
  for (std::size_t j = 0; j < truth.size(); ++j) {
    const Eigen::Vector3d p = truth[j].translation();
    const long cx = std::lround(std::floor(p.x() / 2.0)), cy = std::lround(std::floor(p.y() / 2.0));
    std::vector<std::size_t> near;
    for (long ox = -1; ox <= 1; ++ox) {
      for (long oy = -1; oy <= 1; ++oy) {
        const auto it = cells.find({cx + ox, cy + oy});
        if (it == cells.end()) continue;
        for (const std::size_t i : it->second) {
          if (i + 300 <= j && (truth[i].translation() - p).norm() < 2.0) near.push_back(i);
        }
      }
    }
    if (!near.empty()) {
      revisits.emplace_back(near[std::uniform_int_distribution<std::size_t>(0, near.size() - 1)(rng)], j);
    }
    cells[{cx, cy}].push_back(j);
  }
  std::shuffle(revisits.begin(), revisits.end(), rng);
  revisits.resize(std::min(revisits.size(), static_cast<std::size_t>(count)));
  std::sort(revisits.begin(), revisits.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  return revisits;
}

// False loops: two poses far apart claimed to be within a few metres of each other.
void addFalseLoops(GraphBenchProblem& p, int count, const Matrix6d& information, std::mt19937& rng) {
  const std::size_t n = p.truth.size();
  std::uniform_int_distribution<std::size_t> any(0, n - 1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < count; ++k) {
    std::size_t i = any(rng), j = any(rng);
    while ((p.truth[i].translation() - p.truth[j].translation()).norm() < 50.0) j = any(rng);
    PoseGraphEdge e;
    e.from = static_cast<std::uint32_t>(std::min(i, j));
    e.to = static_cast<std::uint32_t>(std::max(i, j));
    e.kind = PoseGraphEdge::Kind::Loop;
    e.T_from_to = se3Exp((Vector6d() << 2.0 * u(rng), 2.0 * u(rng), 0.0, 0.0, 0.0, 0.2 * u(rng)).finished());
    e.information = information;
    p.edges.push_back(e);
  }
}

GraphBenchProblem makeProblem(const GraphBenchSetup& s) {
  std::mt19937 rng(s.seed);
  GraphBenchProblem p;
  p.truth = drivePoses(driveRoute(s, rng));
  for (std::size_t i = 0; i + 1 < p.truth.size(); ++i) {
    p.edges.push_back(
        measuredEdge(p.truth, i, i + 1, PoseGraphEdge::Kind::Odometry, s.odo_sigma_t, s.odo_sigma_r, rng));
  }
  const auto revisits = drawRevisits(p.truth, s.loops, rng);
  for (const auto& [i, j] : revisits) {
    p.edges.push_back(
        measuredEdge(p.truth, i, j, PoseGraphEdge::Kind::Loop, s.loop_sigma_t, s.loop_sigma_r, rng));
  }
  p.loops = revisits.size();
  addFalseLoops(p, s.outliers, diagonalInformation(s.loop_sigma_t, s.loop_sigma_r), rng);
  return p;
}

struct GraphBenchOutcome {
  graph::OptimiseResult result;
  std::size_t edges = 0;
  ErrorStats before, after;
  double path_m = 0.0;
  std::vector<double> true_weights;  // of the true loops
  std::size_t true_rejected = 0;     // true loops with a weight below 0.1
  std::size_t false_rejected = 0;    // false loops with a weight below 0.1
};

// The optimisation from the odometry-chained initial guess, and its errors against the truth.
GraphBenchOutcome runBench(const GraphBenchProblem& p, const graph::OptimiseOptions& options) {
  const std::size_t n = p.truth.size();
  graph::PoseGraph g;
  Eigen::Isometry3d T = p.truth[0];
  g.addPose(0, T);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    T = orthonormalised(T * p.edges[i].T_from_to);
    g.addPose(static_cast<std::uint32_t>(i + 1), T);
  }
  for (const PoseGraphEdge& e : p.edges) g.addEdge(e);
  GraphBenchOutcome o;
  o.edges = g.numEdges();
  o.before = errorsAgainst(p.truth, g);
  for (std::size_t i = 1; i < n; ++i)
    o.path_m += (p.truth[i].translation() - p.truth[i - 1].translation()).norm();

  o.result = g.optimise(options);
  o.after = errorsAgainst(p.truth, g);
  const std::vector<double>& w = o.result.loop_weights;
  o.true_weights.assign(w.begin(), w.begin() + static_cast<long>(p.loops));
  for (std::size_t k = p.loops; k < w.size(); ++k) o.false_rejected += w[k] < 0.1 ? 1 : 0;
  for (const double x : o.true_weights) o.true_rejected += x < 0.1 ? 1 : 0;
  return o;
}

std::string kernelDescription(const graph::OptimiseOptions& options) {
  std::ostringstream kernel_desc;
  if (options.loop_kernel == graph::Robust::DCS) kernel_desc << "DCS phi " << options.dcs_phi;
  if (options.loop_kernel == graph::Robust::Cauchy) kernel_desc << "Cauchy c " << options.cauchy_c;
  if (options.loop_kernel == graph::Robust::None) kernel_desc << "none";
  if (options.loop_kernel != graph::Robust::None && options.anneal_factor > 1.0) {
    kernel_desc << ", annealed /" << options.anneal_factor << " per step";
  }
  return kernel_desc.str();
}

void printReport(const GraphBenchOptions& opts, const GraphBenchProblem& p, const GraphBenchOutcome& o) {
  const GraphBenchSetup& s = opts.setup;
  const graph::OptimiseResult& r = o.result;
  const std::size_t n = p.truth.size();
  const double other_ms = r.time_ms - r.analyse_ms - r.factorise_ms - r.linearise_ms - r.solve_ms;
  std::cout << std::fixed;
  std::cout << "bench graph\n"
            << "  graph        " << n << " poses, " << o.edges << " edges (" << n - 1 << " odometry, "
            << p.loops << " loops, " << s.outliers << " false loops), " << std::setprecision(1)
            << o.path_m / 1000.0 << " km grid drive (" << s.grid << " x " << s.grid << " intersections, "
            << s.block_m << " m blocks), seed " << s.seed << "\n"
            << "  noise        odometry " << std::setprecision(3) << s.odo_sigma_t << " m / "
            << s.odo_sigma_r * 1e3 << " mrad per step, loops " << s.loop_sigma_t << " m / "
            << s.loop_sigma_r * 1e3 << " mrad (information = 1 / sigma^2)\n"
            << "  solver       Levenberg-Marquardt, CHOLMOD " << graph::cholmodVersion()
            << " supernodal, ordering " << r.ordering << ", " << r.variables << " variables, "
            << std::setprecision(0) << r.factor_nonzeros << " entries in L; loop kernel "
            << kernelDescription(opts.optimise) << "\n"
            << "  BLAS         " << graph::blasDescription() << "\n"
            << "  iterations   " << r.iterations << " (" << r.accepted << " accepted), "
            << (r.converged ? "converged" : "not converged") << ": " << graph::toString(r.stop) << "\n"
            << std::setprecision(1) << "  time         " << r.time_ms << " ms total: analysis "
            << r.analyse_ms << " ms, factorisation " << r.factorise_ms << " ms (" << std::setprecision(2)
            << r.factorise_ms / std::max(1, r.iterations) << " ms each), solves " << std::setprecision(1)
            << r.solve_ms << " ms, linearisation " << r.linearise_ms << " ms, other (cost, updates) "
            << other_ms << " ms\n"
            << std::scientific << std::setprecision(4) << "  cost         initial " << r.initial_cost
            << ", final " << r.final_cost << std::fixed << std::setprecision(2);
  const double dof = 6.0 * static_cast<double>(o.edges) - static_cast<double>(r.variables);
  if (dof > 0) std::cout << " (" << r.final_cost / dof << " per degree of freedom)";
  std::cout << "\n"
            << std::setprecision(3) << "  position     RMS error vs truth: before " << o.before.rms_t
            << " m (max " << o.before.max_t << " m), after " << o.after.rms_t << " m (max " << o.after.max_t
            << " m)\n"
            << std::setprecision(3) << "  rotation     RMS error vs truth: before " << o.before.rms_r * 1e3
            << " mrad, after " << o.after.rms_r * 1e3 << " mrad\n"
            << "  loop weights true loops: median " << eval::quantile(o.true_weights, 0.5) << ", min "
            << eval::quantile(o.true_weights, 0.0) << ", " << o.true_rejected << " below 0.1";
  if (s.outliers > 0)
    std::cout << "; false loops: " << o.false_rejected << " of " << s.outliers << " below 0.1";
  std::cout << "\n";
}

}  // namespace

int benchGraph(const Args& args) {
  const GraphBenchOptions options = parseOptions(args);
  const GraphBenchProblem problem = makeProblem(options.setup);
  const GraphBenchOutcome outcome = runBench(problem, options.optimise);
  printReport(options, problem, outcome);
  return outcome.result.converged ? 0 : 1;
}

}  // namespace suma::cli
