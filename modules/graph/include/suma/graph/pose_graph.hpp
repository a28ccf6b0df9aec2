#pragma once
// The SE(3) pose graph: poses (T_world_scan), relative-pose edges with 6x6 information, and a
// Levenberg-Marquardt optimiser over a sparse Cholesky factorisation (CHOLMOD, supernodal).
//
// Conventions (suma/core/se3.hpp and edge_residual.hpp have the formulas):
//   * twists and information matrices are ordered (tx, ty, tz, rx, ry, rz);
//   * an edge measures Z = T_from_to = T_from^-1 T_to (it maps points of `to` into `from`); its
//     information is that of a LEFT perturbation of the measurement, Z = exp(xi^) Z_true;
//   * the residual is r = Log(T_from^-1 T_to Z^-1), so the prediction is exp(r^) Z, and the cost is
//     sum_e rho_e(r_e^T Omega_e r_e), rho the identity on odometry edges and the loop kernel on loop
//     edges;
//   * the optimiser updates each pose on the right, T <- T exp(dx^) (dx in the pose's own frame).
// The lowest-id pose is held fixed (the gauge); setFixed() holds others.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "suma/core/pose_graph_edge.hpp"
#include "suma/core/se3.hpp"

namespace suma::graph {

/// Robust kernel of the loop edges (odometry edges are never robustified).
enum class Robust {
  None,  ///< plain least squares
  DCS,   ///< Dynamic Covariance Scaling (Agarwal et al. 2013): s = min(1, 2 phi / (phi + chi2)), Omega *= s^2
  Cauchy,  ///< rho(chi2) = c^2 log(1 + chi2 / c^2)
};

struct OptimiseOptions {
  int max_iterations = 20;  ///< linear solves (accepted or rejected LM steps), >= 0
  /// Stop once an accepted step decreases the cost by less than this fraction.
  double stop_relative_decrease = 1e-6;
  /// Stop once the largest component of a step is below this (metres or radians).
  double stop_step = 1e-10;
  Robust loop_kernel = Robust::DCS;
  /// DCS phi: loops with chi2 <= phi keep their full information, s^2 = 4 phi^2 / (phi + chi2)^2
  /// beyond. chi2 = r^T Omega r is in the units of the information's calibration; for an
  /// information that matches the noise a true 6-dof loop has chi2 ~ 6 (99 %: 16.8), so phi = 20
  /// keeps true loops and still suppresses a false one by orders of magnitude (phi = 1, the
  /// paper's value, scales true loops by ~0.1 and biases the solution towards the odometry).
  double dcs_phi = 20.0;
  double cauchy_c = 1.0;  ///< Cauchy kernel width (in sqrt(chi2))
  /// Cauchy width of the position priors (GNSS), in sqrt(chi2): a prior several sigmas off keeps
  /// little weight, so a multipath fix the gates let through cannot pull the graph far.
  double prior_cauchy_c = 3.0;
  /// Kernel annealing (graduated non-convexity) for starts far from the solution, where every loop
  /// has a chi2 far above phi and a kernel applied as is would see only flat, ignored loops: the
  /// kernel starts wide enough to trust every loop at the initial estimate (phi = the largest loop
  /// chi2: least squares) and narrows by this factor per accepted step down to dcs_phi (or
  /// cauchy_c^2). The stopping criteria apply once it has. <= 1: no annealing.
  double anneal_factor = 10.0;
  /// With position priors: the lowest pose is free during the optimisation (the priors fix the
  /// frame), and the result is then moved rigidly so that the lowest pose is where it started. The
  /// optimum of a graph whose priors' frame is an unknown of its own (the priors' frame estimated
  /// outside the graph, decision 110): the chain reaches the priors in one optimisation instead of
  /// bending around a held first pose. No effect without priors or with setHoldLowest(false).
  bool reanchor_lowest = false;
  bool verbose = false;  ///< one line per iteration on stderr
  /// When set and true, optimise() stops at the next iteration with the best estimate so far.
  const std::atomic<bool>* cancel = nullptr;
};

/// Why optimise() stopped.
enum class StopReason {
  NothingToOptimise,    ///< no free pose or no edge
  Cancelled,            ///< OptimiseOptions::cancel was set
  ZeroGradient,         ///< the cost or its gradient is zero
  MaxIterations,        ///< max_iterations linear solves ran
  RelativeDecrease,     ///< an accepted step decreased the cost by less than stop_relative_decrease
  SmallStep,            ///< an accepted step was below stop_step
  SmallStepNoDecrease,  ///< a rejected step was below stop_step: no decrease is left
};
/// A human-readable sentence ("max_iterations reached", ...); the report's optimiser_last.
const char* toString(StopReason r);

struct OptimiseResult {
  int iterations = 0;  ///< linear solves
  int accepted = 0;    ///< of which accepted
  double initial_cost = 0.0, final_cost = 0.0;
  double time_ms = 0.0;          ///< the whole optimise() call
  double factorise_ms = 0.0;     ///< numeric factorisations (cholmod_factorize), all iterations
  double analyse_ms = 0.0;       ///< symbolic analysis (cholmod_analyze), 0 when reused
  double linearise_ms = 0.0;     ///< residuals, Jacobians and Hessian assembly, all iterations
  double solve_ms = 0.0;         ///< triangular solves (cholmod_solve2), all iterations
  std::string ordering;          ///< the fill-reducing ordering CHOLMOD chose ("AMD", "METIS", ...)
  double factor_nonzeros = 0.0;  ///< entries of the Cholesky factor L
  std::size_t variables = 0;     ///< 6 x free poses
  StopReason stop = StopReason::NothingToOptimise;  ///< why it stopped
  bool converged = false;  ///< a stopping criterion was met (stop is neither MaxIterations nor Cancelled)
  bool cancelled = false;  ///< stop == Cancelled
  bool analysed = false;   ///< this call ran a symbolic analysis (false: the previous one was reused)
  /// Per loop edge, in insertion order: the factor its information was scaled by at the final
  /// estimate (DCS: s^2, Cauchy: 1 / (1 + chi2 / c^2), None: 1). Near 0: the loop was rejected.
  std::vector<double> loop_weights;
};

/// A unary factor on one pose's position (a GNSS fix): the point `lever` of the pose's frame is
/// measured at `position` (world frame) with 3x3 `information`; r = T_world * lever - position,
/// under the Cauchy kernel of OptimiseOptions::prior_cauchy_c.
struct PositionPrior {
  std::uint32_t id = 0;
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

class PoseGraph {
 public:
  PoseGraph();
  ~PoseGraph();
  /// Copies poses and edges; the copy starts without the cached factorisation.
  PoseGraph(const PoseGraph& other);
  PoseGraph& operator=(const PoseGraph& other);
  PoseGraph(PoseGraph&&) noexcept;
  PoseGraph& operator=(PoseGraph&&) noexcept;

  /// Adds a pose with its initial estimate; re-adding an id replaces the estimate. Throws
  /// suma::Error when T_world is not finite or its rotation is not orthonormal.
  void addPose(std::uint32_t id, const Eigen::Isometry3d& T_world);
  /// Holds a pose at its current estimate (the lowest id is always held). Throws for unknown ids.
  void setFixed(std::uint32_t id, bool fixed = true);
  /// Throws suma::Error naming the ids when a pose is unknown, from == to, the transform is not
  /// rigid, or the information is not finite, symmetric and positive semi-definite (eigenvalues
  /// down to -1e-4 of the largest are rounding: they are clamped to 0).
  void addEdge(const PoseGraphEdge& edge);

  /// Throws suma::Error for an unknown pose, non-finite values or an information that is not
  /// symmetric positive semi-definite. The lowest-id pose stays held (the gauge) as without priors.
  void addPositionPrior(const PositionPrior& prior);
  const std::vector<PositionPrior>& positionPriors() const { return priors_; }
  /// Removes every position prior (the structure, and so the symbolic analysis, stays: priors only
  /// touch the diagonal blocks). The online GNSS factors replace their priors with each estimate.
  void clearPositionPriors();
  /// false: the lowest-id pose is not held either (position priors that span the space fix the
  /// frame; without them the problem has no gauge). Default true.
  void setHoldLowest(bool hold) { hold_lowest_ = hold; }
  /// Robust weight of positionPriors()[k] after the last optimisation (1 before).
  double priorWeight(std::size_t k) const { return k < prior_weights_.size() ? prior_weights_[k] : 1.0; }

  OptimiseResult optimise(const OptimiseOptions& options = {});

  bool hasPose(std::uint32_t id) const { return index_.count(id) > 0; }
  /// The current estimate; throws suma::Error for an unknown id.
  const Eigen::Isometry3d& pose(std::uint32_t id) const;
  /// Every pose, in insertion order.
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> poses() const;
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  std::size_t numPoses() const { return ids_.size(); }
  std::size_t numEdges() const { return edges_.size(); }
  /// Robust weight of edges()[edge_index] after the last optimisation (1 for odometry edges and
  /// for edges not optimised yet); see OptimiseResult::loop_weights.
  double loopWeight(std::size_t edge_index) const;
  /// The cost at the current estimates.
  double cost(const OptimiseOptions& options = {}) const;
  /// Symbolic analyses run so far (one per distinct graph structure).
  std::size_t analysisCount() const { return analyses_; }

  /// Checks an edge's transform and information (not its ids); throws suma::Error.
  static void checkEdge(const PoseGraphEdge& edge);
  /// Checks a pose (finite, orthonormal rotation); throws suma::Error naming `id`.
  static void checkPose(std::uint32_t id, const Eigen::Isometry3d& T_world);

 private:
  struct Solver;
  class AnnealedKernel;

  /// Index of the pose with the lowest id (ids_ not empty).
  std::size_t lowestIndex() const;
  /// Per pose, its variable's index in the solve, -1 when held (fixed, or the lowest with hold_lowest).
  std::vector<int> variableIndices(bool hold_lowest) const;
  // The steps of optimise(): the kernel's initial widening, the Gauss-Newton system at the current
  // estimates (returns the annealed cost), the symbolic analysis when the structure is new, one
  // damped solve (false: not positive definite), the Levenberg-Marquardt iterations.
  double initialWidening(const OptimiseOptions& options) const;
  double linearise(const OptimiseOptions& kernel, OptimiseResult& res);
  void analyse(OptimiseResult& res);
  bool solveDamped(double lambda, double floor, Eigen::VectorXd& dx, OptimiseResult& res);
  StopReason iterate(const OptimiseOptions& options, AnnealedKernel& kernel, double cost,
                     OptimiseResult& res);
  double evaluate(const std::vector<Eigen::Isometry3d>& poses, const OptimiseOptions& options,
                  std::vector<double>* weights) const;

  std::unordered_map<std::uint32_t, std::size_t> index_;
  std::vector<std::uint32_t> ids_;
  std::vector<Eigen::Isometry3d> poses_;
  std::vector<char> fixed_;
  std::vector<PoseGraphEdge> edges_;
  std::vector<std::pair<std::size_t, std::size_t>> edge_poses_;  // per edge: indices of from, to
  std::vector<double> weights_;                                  // per edge, after the last optimisation
  std::vector<PositionPrior> priors_;
  std::vector<std::size_t> prior_poses_;  // per prior: index of its pose
  mutable std::vector<double> prior_weights_;
  bool hold_lowest_ = true;
  std::unique_ptr<Solver> solver_;
  std::size_t analyses_ = 0;
};

}  // namespace suma::graph
