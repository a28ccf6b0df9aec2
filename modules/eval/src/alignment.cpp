#include "suma/eval/alignment.hpp"

#include <Eigen/SVD>

#include "suma/core/errors.hpp"

namespace suma::eval {

namespace {

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& x : p) sum += x;
  return sum / static_cast<double>(p.size());
}

}  // namespace

std::string alignmentName(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return "none";
    case Alignment::kSe3:
      return "se3";
    case Alignment::kSim3:
      return "sim3";
  }
  return "?";
}

Alignment parseAlignment(const std::string& name) {
  if (name == "none") return Alignment::kNone;
  if (name == "se3") return Alignment::kSe3;
  if (name == "sim3") return Alignment::kSim3;
  throw ConfigError("unknown alignment '" + name + "' (none, se3 or sim3)");
}

Similarity alignPoints(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                       Alignment mode) {
  if (src.size() != dst.size() || src.empty()) {
    throw Error("alignment: " + std::to_string(src.size()) + " source and " + std::to_string(dst.size()) +
                " target points (need equal, non-zero counts)");
  }
  Similarity s;
  if (mode == Alignment::kNone) return s;
  const Eigen::Vector3d mu_src = centroid(src), mu_dst = centroid(dst);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var_src = 0.0;
  for (std::size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3d a = src[i] - mu_src;
    cov += (dst[i] - mu_dst) * a.transpose();
    var_src += a.squaredNorm();
  }
  const double n = static_cast<double>(src.size());
  cov /= n;
  var_src /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d d = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) d.z() = -1.0;  // no reflection
  s.R = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  if (mode == Alignment::kSim3) {
    if (!(var_src > 0.0))
      throw Error("sim3 alignment: the estimated positions are all equal (no scale to fit)");
    s.scale = svd.singularValues().dot(d) / var_src;
  }
  s.t = mu_dst - s.scale * (s.R * mu_src);
  return s;
}

}  // namespace suma::eval
