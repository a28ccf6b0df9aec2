#include "suma/graph/pose_graph.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "cholmod_wrapper.hpp"
#include "suma/core/errors.hpp"
#include "suma/graph/edge_residual.hpp"

namespace suma::graph {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string edgeName(const PoseGraphEdge& e) {
  return "pose graph: edge " + std::to_string(e.from) + " -> " + std::to_string(e.to);
}

// Robust cost of one edge of squared Mahalanobis error chi2, and the weight (d cost / d chi2) its
// information is scaled by in the normal equations.
// A position prior's residual (world frame) and, when asked, its Jacobian for the right update
// T exp(dx): d(T exp(dx) l) = R (dt + dw x l), so J = [R, -R [l]x].
Eigen::Vector3d priorResidual(const Eigen::Isometry3d& T, const PositionPrior& p,
                              Eigen::Matrix<double, 3, 6>* J = nullptr) {
  if (J) {
    const Eigen::Matrix3d& R = T.linear();
    const Eigen::Vector3d& l = p.lever;
    Eigen::Matrix3d lx;
    lx << 0, -l.z(), l.y(), l.z(), 0, -l.x(), -l.y(), l.x(), 0;
    J->leftCols<3>() = R;
    J->rightCols<3>() = -R * lx;
  }
  return T * p.lever - p.position;
}

double cauchy(double chi2, double c, double* weight) {
  const double c2 = c * c;
  *weight = 1.0 / (1.0 + chi2 / c2);
  return c2 * std::log1p(chi2 / c2);
}

double robustCost(double chi2, bool loop, const OptimiseOptions& o, double* weight) {
  if (!loop || o.loop_kernel == Robust::None) {
    *weight = 1.0;
    return chi2;
  }
  if (o.loop_kernel == Robust::DCS) {
    // DCS is the switchable-constraint cost s^2 chi2 + phi (1 - s)^2 minimised over s in closed
    // form; by the envelope theorem its derivative in chi2 is s^2.
    const double s = std::min(1.0, 2.0 * o.dcs_phi / (o.dcs_phi + chi2));
    *weight = s * s;
    return s * s * chi2 + o.dcs_phi * (1.0 - s) * (1.0 - s);
  }
  const double c2 = o.cauchy_c * o.cauchy_c;
  *weight = 1.0 / (1.0 + chi2 / c2);
  return c2 * std::log1p(chi2 / c2);
}

void checkOptions(const OptimiseOptions& o) {
  if (o.max_iterations < 0) throw Error("pose graph: max_iterations must be >= 0");
  if (!(o.stop_relative_decrease >= 0.0) || !(o.stop_step >= 0.0)) {
    throw Error("pose graph: stop_relative_decrease and stop_step must be >= 0");
  }
  if (!(o.dcs_phi > 0.0) || !std::isfinite(o.dcs_phi)) throw Error("pose graph: dcs_phi must be > 0");
  if (!(o.cauchy_c > 0.0) || !std::isfinite(o.cauchy_c)) throw Error("pose graph: cauchy_c must be > 0");
  if (!std::isfinite(o.anneal_factor)) throw Error("pose graph: anneal_factor must be finite");
  if (!(o.prior_cauchy_c > 0.0) || !std::isfinite(o.prior_cauchy_c))
    throw Error("pose graph: prior_cauchy_c must be > 0");
}

}  // namespace

// The reduced Hessian (free poses only) as CHOLMOD sees it, and its symbolic factor. The variable
// blocks are numbered in a fill-reducing, postordered order computed once per structure on the
// block graph, and the matrix is assembled already in that order (lower triangle, stype -1), so
// that the analysis takes it as is and cholmod_factorize neither permutes nor transposes it.
// Block column a holds the lower triangle of its diagonal block, then a 6x6 block for each
// neighbour b > a, in increasing order.
struct PoseGraph::Solver {
  CholmodCommon common;
  CholmodSparse A;
  CholmodFactor L;
  // The structure the analysis was done for, as given (variables in pose order).
  std::vector<int> key_var;
  std::vector<std::pair<int, int>> key_pairs;
  // The same in solver order.
  std::vector<int> var;                    // per pose: its variable block, -1 when fixed
  std::vector<std::pair<int, int>> pairs;  // unique (a, b), a < b, sorted
  int blocks = 0;
  std::vector<int> nbr_begin;  // per block column: its first entry in `pairs`
  std::vector<int> colp;       // scalar column pointers (6 blocks + 1)
  std::vector<int> diag_pos;   // position of each diagonal entry in the values
  // Per-iteration data.
  std::vector<int> edge_slot;  // per edge: index of its off-diagonal block in its column, or -1
  std::vector<double> Hx;      // undamped Hessian values, CHOLMOD's layout
  Eigen::VectorXd g;           // gradient J^T W r
  Eigen::VectorXd D;           // LM damping scale
  std::string ordering;        // of the analysis
  double factor_nonzeros = 0.0;

  Solver() : A(common), L(common) { common.useMatrixOrder(); }

  bool setStructure(const std::vector<int>& new_var,
                    const std::vector<std::pair<std::size_t, std::size_t>>& edge_poses);

  int neighbours(int a) const { return nbr_begin[a + 1] - nbr_begin[a]; }

  void addDiagonal(int a, const Matrix6d& M) {
    for (int k = 0; k < 6; ++k) {
      double* col = Hx.data() + colp[6 * a + k] - k;  // row r at col[r], r >= k
      for (int r = k; r < 6; ++r) col[r] += M(r, k);
    }
  }
  // M is the block of rows of b, columns of a (a < b; `slot` is b's place among a's neighbours).
  void addOffDiagonal(int a, int slot, const Matrix6d& M) {
    for (int k = 0; k < 6; ++k) {
      double* col = Hx.data() + colp[6 * a + k] + (6 - k) + std::ptrdiff_t{6} * slot;
      for (int r = 0; r < 6; ++r) col[r] += M(r, k);
    }
  }
};

// Unique block pairs (lo, hi), sorted, of the edges between free poses.
namespace {
std::vector<std::pair<int, int>> blockPairs(
    const std::vector<int>& var, const std::vector<std::pair<std::size_t, std::size_t>>& edge_poses) {
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(edge_poses.size());
  for (const auto& [pf, pt] : edge_poses) {
    const int a = var[pf], b = var[pt];
    if (a >= 0 && b >= 0 && a != b) pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}
}  // namespace

// Builds the block structure for the variables `new_var` (in pose order) and the edges (pose
// indices). Returns true when it differs from the one the symbolic factor was computed for.
bool PoseGraph::Solver::setStructure(const std::vector<int>& new_var,
                                     const std::vector<std::pair<std::size_t, std::size_t>>& edge_poses) {
  std::vector<std::pair<int, int>> new_pairs = blockPairs(new_var, edge_poses);
  const bool same = static_cast<bool>(L) && new_var == key_var && new_pairs == key_pairs;

  if (!same) {
    key_var = new_var;
    key_pairs = std::move(new_pairs);
    blocks = 0;
    for (const int v : key_var) blocks = std::max(blocks, v + 1);
    // Renumber the blocks in a fill-reducing order.
    const std::vector<int> order = fillReducingOrder(blocks, key_pairs, &ordering);
    std::vector<int> position(static_cast<std::size_t>(blocks));
    for (int k = 0; k < blocks; ++k)
      position[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k;
    var = key_var;
    for (int& v : var) {
      if (v >= 0) v = position[static_cast<std::size_t>(v)];
    }
    pairs = blockPairs(var, edge_poses);
    nbr_begin.assign(static_cast<std::size_t>(blocks) + 1, 0);
    for (const auto& p : pairs) ++nbr_begin[static_cast<std::size_t>(p.first) + 1];
    for (int a = 0; a < blocks; ++a) nbr_begin[a + 1] += nbr_begin[a];
    const int n = 6 * blocks;
    colp.assign(static_cast<std::size_t>(n) + 1, 0);
    diag_pos.assign(static_cast<std::size_t>(n), 0);
    for (int a = 0; a < blocks; ++a) {
      for (int k = 0; k < 6; ++k) {
        const int c = 6 * a + k;
        diag_pos[c] = colp[c];
        colp[c + 1] = colp[c] + (6 - k) + 6 * neighbours(a);
      }
    }
    const std::size_t nnz = static_cast<std::size_t>(colp[n]);
    L.reset();
    A.allocate(static_cast<std::size_t>(n), nnz, /*stype=*/-1);
    std::copy(colp.begin(), colp.end(), A.colPointers());
    int* rows = A.rowIndices();
    for (int a = 0; a < blocks; ++a) {
      for (int k = 0; k < 6; ++k) {
        for (int r = k; r < 6; ++r) *rows++ = 6 * a + r;
        for (int q = nbr_begin[a]; q < nbr_begin[a + 1]; ++q) {
          const int b = pairs[static_cast<std::size_t>(q)].second;
          for (int r = 0; r < 6; ++r) *rows++ = 6 * b + r;
        }
      }
    }
    Hx.assign(nnz, 0.0);
    g.resize(n);
    D.resize(n);
  }
  // Per-edge slots (also when the structure is the same: edges may repeat a pair).
  edge_slot.assign(edge_poses.size(), -1);
  for (std::size_t k = 0; k < edge_poses.size(); ++k) {
    const int a = var[edge_poses[k].first], b = var[edge_poses[k].second];
    if (a < 0 || b < 0 || a == b) continue;
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    const auto first = pairs.begin() + nbr_begin[key.first], last = pairs.begin() + nbr_begin[key.first + 1];
    edge_slot[k] = static_cast<int>(std::lower_bound(first, last, key) - first);
  }
  return !same;
}

PoseGraph::PoseGraph() = default;
PoseGraph::~PoseGraph() = default;
PoseGraph::PoseGraph(PoseGraph&&) noexcept = default;
PoseGraph& PoseGraph::operator=(PoseGraph&&) noexcept = default;

PoseGraph::PoseGraph(const PoseGraph& other)
    : index_(other.index_),
      ids_(other.ids_),
      poses_(other.poses_),
      fixed_(other.fixed_),
      edges_(other.edges_),
      edge_poses_(other.edge_poses_),
      weights_(other.weights_),
      priors_(other.priors_),
      prior_poses_(other.prior_poses_),
      prior_weights_(other.prior_weights_),
      hold_lowest_(other.hold_lowest_),
      analyses_(other.analyses_) {}

PoseGraph& PoseGraph::operator=(const PoseGraph& other) {
  if (this != &other) {
    PoseGraph copy(other);
    *this = std::move(copy);
  }
  return *this;
}

void PoseGraph::checkPose(std::uint32_t id, const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) throw Error("pose graph: pose " + std::to_string(id) + " is not finite");
  const double dev =
      (T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (dev > 1e-6 || T.linear().determinant() < 0.0) {
    throw Error("pose graph: the rotation of pose " + std::to_string(id) +
                " is not orthonormal (|R^T R - I| = " + std::to_string(dev) + ")");
  }
}

void PoseGraph::checkEdge(const PoseGraphEdge& e) {
  if (e.from == e.to) throw Error(edgeName(e) + " connects a pose to itself");
  const Eigen::Isometry3d& Z = e.T_from_to;
  if (!Z.matrix().allFinite()) throw Error(edgeName(e) + ": the transform is not finite");
  const double dev =
      (Z.linear().transpose() * Z.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (dev > 1e-6 || Z.linear().determinant() < 0.0) {
    throw Error(edgeName(e) + ": the rotation is not orthonormal (|R^T R - I| = " + std::to_string(dev) +
                ")");
  }
  const Matrix6d& I = e.information;
  if (!I.allFinite()) throw Error(edgeName(e) + ": the information is not finite");
  const double scale = std::max(1.0, I.cwiseAbs().maxCoeff());
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw Error(edgeName(e) + ": the information is not symmetric");
  }
  // Informations summed in floating point (ICP on the GPU) can have eigenvalues slightly below 0
  // along degenerate directions: tolerated (and clamped by addEdge); clearly negative ones are not.
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (I + I.transpose()), Eigen::EigenvaluesOnly);
  if (es.eigenvalues().minCoeff() < -1e-4 * std::max(1e-300, es.eigenvalues().cwiseAbs().maxCoeff())) {
    throw Error(edgeName(e) + ": the information is not positive semi-definite (smallest eigenvalue " +
                std::to_string(es.eigenvalues().minCoeff()) + ")");
  }
}

void PoseGraph::addPose(std::uint32_t id, const Eigen::Isometry3d& T_world) {
  checkPose(id, T_world);
  const auto it = index_.find(id);
  if (it != index_.end()) {
    poses_[it->second] = T_world;
    return;
  }
  index_.emplace(id, ids_.size());
  ids_.push_back(id);
  poses_.push_back(T_world);
  fixed_.push_back(0);
}

void PoseGraph::setFixed(std::uint32_t id, bool fixed) {
  const auto it = index_.find(id);
  if (it == index_.end()) throw Error("pose graph: cannot fix unknown pose " + std::to_string(id));
  fixed_[it->second] = fixed ? 1 : 0;
}

void PoseGraph::addEdge(const PoseGraphEdge& edge) {
  for (const std::uint32_t id : {edge.from, edge.to}) {
    if (index_.count(id) == 0) throw Error(edgeName(edge) + " refers to unknown pose " + std::to_string(id));
  }
  checkEdge(edge);
  PoseGraphEdge e = edge;
  e.information = 0.5 * (edge.information + edge.information.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(e.information);
  if (es.eigenvalues().minCoeff() < 0.0) {  // slightly negative (see checkEdge): project onto PSD
    e.information =
        es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
  }
  edges_.push_back(e);
  edge_poses_.emplace_back(index_.at(edge.from), index_.at(edge.to));
  weights_.push_back(1.0);
}

void PoseGraph::addPositionPrior(const PositionPrior& p) {
  const auto it = index_.find(p.id);
  const std::string name = "pose graph: position prior on pose " + std::to_string(p.id);
  if (it == index_.end()) throw Error(name + ": unknown pose");
  if (!p.lever.allFinite() || !p.position.allFinite() || !p.information.allFinite())
    throw Error(name + ": not finite");
  if ((p.information - p.information.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * std::max(1.0, p.information.cwiseAbs().maxCoeff()))
    throw Error(name + ": information not symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(p.information);
  if (es.eigenvalues().minCoeff() < -1e-9 * std::max(1e-300, es.eigenvalues().cwiseAbs().maxCoeff()))
    throw Error(name + ": information not positive semi-definite");
  priors_.push_back(p);
  prior_poses_.push_back(it->second);
}

void PoseGraph::clearPositionPriors() {
  priors_.clear();
  prior_poses_.clear();
  prior_weights_.clear();
}

const Eigen::Isometry3d& PoseGraph::pose(std::uint32_t id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) throw Error("pose graph: unknown pose " + std::to_string(id));
  return poses_[it->second];
}

std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> PoseGraph::poses() const {
  std::vector<std::pair<std::uint32_t, Eigen::Isometry3d>> out;
  out.reserve(ids_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) out.emplace_back(ids_[i], poses_[i]);
  return out;
}

double PoseGraph::loopWeight(std::size_t edge_index) const {
  if (edge_index >= weights_.size()) {
    throw Error("pose graph: edge index " + std::to_string(edge_index) + " out of range (" +
                std::to_string(weights_.size()) + " edges)");
  }
  return weights_[edge_index];
}

double PoseGraph::cost(const OptimiseOptions& options) const {
  checkOptions(options);
  return evaluate(poses_, options, nullptr);
}

std::size_t PoseGraph::lowestIndex() const {
  return static_cast<std::size_t>(std::min_element(ids_.begin(), ids_.end()) - ids_.begin());
}

std::vector<int> PoseGraph::variableIndices(bool hold_lowest) const {
  std::vector<int> var(ids_.size(), -1);
  if (ids_.empty()) return var;
  const std::size_t gauge = lowestIndex();
  int next = 0;
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    if ((i != gauge || !hold_lowest) && fixed_[i] == 0) var[i] = next++;
  }
  return var;
}

double PoseGraph::evaluate(const std::vector<Eigen::Isometry3d>& poses, const OptimiseOptions& options,
                           std::vector<double>* weights) const {
  double total = 0.0;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const PoseGraphEdge& e = edges_[k];
    const Vector6d r = edgeResidual(poses[edge_poses_[k].first], poses[edge_poses_[k].second], e.T_from_to);
    double w;
    total += robustCost(r.dot(e.information * r), e.kind == PoseGraphEdge::Kind::Loop, options, &w);
    if (weights != nullptr) (*weights)[k] = w;
  }
  if (weights != nullptr) prior_weights_.resize(priors_.size());
  for (std::size_t k = 0; k < priors_.size(); ++k) {
    const Eigen::Vector3d r = priorResidual(poses[prior_poses_[k]], priors_[k]);
    double w;
    total += cauchy(r.dot(priors_[k].information * r), options.prior_cauchy_c, &w);
    if (weights != nullptr) prior_weights_[k] = w;
  }
  return total;
}

// Kernel annealing (see OptimiseOptions::anneal_factor): the loop kernel of the LM iterations,
// widened by a factor that starts large enough to trust every loop at the initial estimate and
// narrows by anneal_factor per accepted step down to 1 (the requested kernel).
class PoseGraph::AnnealedKernel {
 public:
  AnnealedKernel(const OptimiseOptions& requested, double widening)
      : requested_(requested), kernel_(requested) {
    set(widening);
  }
  const OptimiseOptions& options() const { return kernel_; }
  double widening() const { return widen_; }
  /// Narrows the kernel one step; false when it already is the requested one.
  bool narrow() {
    if (widen_ <= 1.0) return false;
    set(std::max(1.0, widen_ / requested_.anneal_factor));
    return true;
  }

 private:
  void set(double f) {
    widen_ = f;
    kernel_.dcs_phi = requested_.dcs_phi * f;
    kernel_.cauchy_c = requested_.cauchy_c * std::sqrt(f);
    kernel_.prior_cauchy_c = requested_.prior_cauchy_c * std::sqrt(f);
  }
  const OptimiseOptions& requested_;
  OptimiseOptions kernel_;
  double widen_ = 1.0;
};

namespace {

// LM damping lambda (times the Hessian's floored diagonal) with Nielsen's update.
struct Damping {
  static constexpr double kLambdaMin = 1e-10, kLambdaMax = 1e12;
  double lambda = 1e-5, nu = 2.0;
  void reject() {
    lambda = std::min(kLambdaMax, lambda * nu);
    nu *= 2.0;
  }
  void accept(double rho) {
    const double t = 2.0 * rho - 1.0;
    lambda = std::max(kLambdaMin, lambda * std::max(1.0 / 3.0, 1.0 - t * t * t));
    nu = 2.0;
  }
};

bool isConvergence(StopReason r) { return r != StopReason::MaxIterations && r != StopReason::Cancelled; }

}  // namespace

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::NothingToOptimise:
      return "nothing to optimise";
    case StopReason::Cancelled:
      return "cancelled";
    case StopReason::ZeroGradient:
      return "zero gradient";
    case StopReason::MaxIterations:
      return "max_iterations reached";
    case StopReason::RelativeDecrease:
      return "relative decrease below stop_relative_decrease";
    case StopReason::SmallStep:
      return "step below stop_step";
    case StopReason::SmallStepNoDecrease:
      return "step below stop_step (no further decrease)";
  }
  return "?";
}

OptimiseResult PoseGraph::optimise(const OptimiseOptions& options) {
  checkOptions(options);
  const Clock::time_point t_start = Clock::now();
  OptimiseResult res;
  const bool reanchor = options.reanchor_lowest && hold_lowest_ && !priors_.empty() && !ids_.empty() &&
                        std::none_of(fixed_.begin(), fixed_.end(), [](char f) { return f != 0; });
  const std::size_t gauge = reanchor ? lowestIndex() : 0;
  const Eigen::Isometry3d gauge_start = reanchor ? poses_[gauge] : Eigen::Isometry3d::Identity();
  const std::vector<int> pose_var = variableIndices(hold_lowest_ && !reanchor);
  const bool free_pose = std::any_of(pose_var.begin(), pose_var.end(), [](int v) { return v >= 0; });
  res.initial_cost = evaluate(poses_, options, nullptr);
  if (!free_pose || (edges_.empty() && priors_.empty())) {
    res.stop = StopReason::NothingToOptimise;
  } else {
    if (!solver_) solver_ = std::make_unique<Solver>();
    solver_->setStructure(pose_var, edge_poses_);
    AnnealedKernel kernel(options, initialWidening(options));
    const double cost = linearise(kernel.options(), res);
    analyse(res);
    res.stop = iterate(options, kernel, cost, res);
  }
  res.converged = isConvergence(res.stop);
  res.cancelled = res.stop == StopReason::Cancelled;
  res.final_cost = evaluate(poses_, options, &weights_);
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    if (edges_[k].kind == PoseGraphEdge::Kind::Loop) res.loop_weights.push_back(weights_[k]);
  }
  if (reanchor) {
    // Position priors and every edge are evaluated above in the optimised frame; the caller's frame
    // is its lowest pose's (edges and loops do not see the rigid move).
    const Eigen::Isometry3d move = gauge_start * poses_[gauge].inverse();
    for (Eigen::Isometry3d& T : poses_) T = orthonormalised(move * T);
  }
  res.time_ms = msSince(t_start);
  if (options.verbose) {
    std::fprintf(stderr, "pose graph: %s after %d iterations (%d accepted), cost %.6g -> %.6g, %.1f ms\n",
                 toString(res.stop), res.iterations, res.accepted, res.initial_cost, res.final_cost,
                 res.time_ms);
  }
  return res;
}

double PoseGraph::initialWidening(const OptimiseOptions& options) const {
  if (options.anneal_factor <= 1.0) return 1.0;
  double widening = 1.0;
  if (options.loop_kernel != Robust::None) {
    double max_chi2 = 0.0;
    for (std::size_t k = 0; k < edges_.size(); ++k) {
      const PoseGraphEdge& e = edges_[k];
      if (e.kind != PoseGraphEdge::Kind::Loop) continue;
      const Vector6d r =
          edgeResidual(poses_[edge_poses_[k].first], poses_[edge_poses_[k].second], e.T_from_to);
      max_chi2 = std::max(max_chi2, r.dot(e.information * r));
    }
    const double width =
        options.loop_kernel == Robust::DCS ? options.dcs_phi : options.cauchy_c * options.cauchy_c;
    widening = std::max(widening, max_chi2 / width);
  }
  // Position priors (always Cauchy) anneal alike: a drifted start trusts every fix at first.
  double max_prior = 0.0;
  for (std::size_t k = 0; k < priors_.size(); ++k) {
    const Eigen::Vector3d r = priorResidual(poses_[prior_poses_[k]], priors_[k]);
    max_prior = std::max(max_prior, r.dot(priors_[k].information * r));
  }
  return std::max(widening, max_prior / (options.prior_cauchy_c * options.prior_cauchy_c));
}

double PoseGraph::linearise(const OptimiseOptions& kernel, OptimiseResult& res) {
  const Clock::time_point t0 = Clock::now();
  Solver& s = *solver_;
  std::fill(s.Hx.begin(), s.Hx.end(), 0.0);
  s.g.setZero();
  double total = 0.0;
  for (std::size_t k = 0; k < edges_.size(); ++k) {
    const PoseGraphEdge& e = edges_[k];
    const int vf = s.var[edge_poses_[k].first], vt = s.var[edge_poses_[k].second];
    Matrix6d Jf, Jt;
    const Vector6d r =
        edgeResidual(poses_[edge_poses_[k].first], poses_[edge_poses_[k].second], e.T_from_to, &Jf, &Jt);
    const Vector6d Or = e.information * r;
    double wk;
    total += robustCost(r.dot(Or), e.kind == PoseGraphEdge::Kind::Loop, kernel, &wk);
    if (vf < 0 && vt < 0) continue;
    const Matrix6d W = wk * e.information;
    const Vector6d Wr = wk * Or;
    Matrix6d WJt;
    if (vt >= 0) {
      WJt.noalias() = W * Jt;
      s.g.segment<6>(Eigen::Index{6} * vt) += Jt.transpose() * Wr;
      s.addDiagonal(vt, Jt.transpose() * WJt);
    }
    if (vf >= 0) {
      s.g.segment<6>(Eigen::Index{6} * vf) += Jf.transpose() * Wr;
      s.addDiagonal(vf, Jf.transpose() * W * Jf);
    }
    if (vf >= 0 && vt >= 0) {
      const Matrix6d Hft = Jf.transpose() * WJt;  // rows of `from`, columns of `to`
      if (vf < vt) {
        s.addOffDiagonal(vf, s.edge_slot[k], Hft.transpose());
      } else {
        s.addOffDiagonal(vt, s.edge_slot[k], Hft);
      }
    }
  }
  for (std::size_t k = 0; k < priors_.size(); ++k) {
    const PositionPrior& p = priors_[k];
    Eigen::Matrix<double, 3, 6> J;
    const Eigen::Vector3d r = priorResidual(poses_[prior_poses_[k]], p, &J);
    const Eigen::Vector3d Or = p.information * r;
    double wk;
    total += cauchy(r.dot(Or), kernel.prior_cauchy_c, &wk);
    const int v = s.var[prior_poses_[k]];
    if (v < 0) continue;
    s.g.segment<6>(Eigen::Index{6} * v) += J.transpose() * (wk * Or);
    s.addDiagonal(v, J.transpose() * (wk * p.information) * J);
  }
  res.linearise_ms += msSince(t0);
  return total;
}

void PoseGraph::analyse(OptimiseResult& res) {
  Solver& s = *solver_;
  if (!s.L) {
    const Clock::time_point t0 = Clock::now();
    s.A.copyValues(s.Hx);  // the values do not matter for the analysis, only the pattern
    s.L.analyse(s.A);
    s.factor_nonzeros = s.common.get()->lnz;
    res.analyse_ms = msSince(t0);
    res.analysed = true;
    ++analyses_;
  }
  res.ordering = s.ordering;
  res.factor_nonzeros = s.factor_nonzeros;
  res.variables = 6 * static_cast<std::size_t>(s.blocks);
}

bool PoseGraph::solveDamped(double lambda, double floor, Eigen::VectorXd& dx, OptimiseResult& res) {
  Solver& s = *solver_;
  const std::size_t n = 6 * static_cast<std::size_t>(s.blocks);
  for (std::size_t c = 0; c < n; ++c) {
    s.D[static_cast<Eigen::Index>(c)] = std::max(s.Hx[static_cast<std::size_t>(s.diag_pos[c])], floor);
  }
  s.A.copyValues(s.Hx);
  double* Ax = s.A.values();
  for (std::size_t c = 0; c < n; ++c) Ax[s.diag_pos[c]] += lambda * s.D[static_cast<Eigen::Index>(c)];
  const Clock::time_point t0 = Clock::now();
  const bool posdef = s.L.factorise(s.A);
  res.factorise_ms += msSince(t0);
  if (!posdef) return false;
  const Clock::time_point t1 = Clock::now();
  s.L.solve(-s.g, dx);
  res.solve_ms += msSince(t1);
  return true;
}

StopReason PoseGraph::iterate(const OptimiseOptions& options, AnnealedKernel& kernel, double cost,
                              OptimiseResult& res) {
  Solver& s = *solver_;
  const std::size_t n = 6 * static_cast<std::size_t>(s.blocks);
  // Damping scale: the Hessian's diagonal (Marquardt), floored so that unconstrained directions
  // (zero or rank-deficient information) still get a small positive pivot.
  double max_diag = 0.0;
  for (std::size_t c = 0; c < n; ++c)
    max_diag = std::max(max_diag, s.Hx[static_cast<std::size_t>(s.diag_pos[c])]);
  const double floor = std::max(1e-12, 1e-9 * max_diag);
  Damping damping;
  std::vector<Eigen::Isometry3d> candidate(poses_.size());
  Eigen::VectorXd dx(static_cast<Eigen::Index>(n));
  while (true) {
    if (options.cancel != nullptr && options.cancel->load()) return StopReason::Cancelled;
    if (cost <= 0.0 || s.g.lpNorm<Eigen::Infinity>() == 0.0) {
      if (!kernel.narrow()) return StopReason::ZeroGradient;
      cost = linearise(kernel.options(), res);
      continue;
    }
    if (res.iterations >= options.max_iterations) return StopReason::MaxIterations;
    ++res.iterations;
    if (!solveDamped(damping.lambda, floor, dx, res)) {
      if (options.verbose) {
        std::fprintf(stderr, "pose graph: it %d not positive definite, lambda %.3g\n", res.iterations,
                     damping.lambda);
      }
      damping.reject();
      continue;
    }
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      candidate[i] = s.var[i] < 0
                         ? poses_[i]
                         : orthonormalised(poses_[i] * se3Exp(dx.segment<6>(Eigen::Index{6} * s.var[i])));
    }
    const double new_cost = evaluate(candidate, kernel.options(), nullptr);
    const double predicted = dx.dot(damping.lambda * s.D.cwiseProduct(dx) - s.g);
    const double rho = (cost - new_cost) / predicted;
    const double step = dx.lpNorm<Eigen::Infinity>();
    if (options.verbose) {
      std::fprintf(stderr,
                   "pose graph: it %d cost %.9g -> %.9g (rho %.3f) lambda %.3g step %.3g kernel x%.3g\n",
                   res.iterations, cost, new_cost, rho, damping.lambda, step, kernel.widening());
    }
    if (new_cost < cost && predicted > 0.0 && rho > 0.0) {
      ++res.accepted;
      poses_.swap(candidate);
      const double decrease = (cost - new_cost) / cost;
      damping.accept(rho);
      if (!kernel.narrow()) {
        if (decrease < options.stop_relative_decrease) return StopReason::RelativeDecrease;
        if (step < options.stop_step) return StopReason::SmallStep;
      }
      cost = linearise(kernel.options(), res);
    } else if (step < options.stop_step) {
      // No decrease left at this kernel width.
      if (!kernel.narrow()) return StopReason::SmallStepNoDecrease;
      cost = linearise(kernel.options(), res);
    } else {
      damping.reject();
    }
  }
}

}  // namespace suma::graph
