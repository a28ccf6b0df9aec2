#pragma once
// Rigid (SE(3)) or similarity (Sim(3)) alignment of one point set onto another, in closed form
// (Umeyama 1991, the SVD form of Horn's method): the transform minimising sum |dst_i - (s R src_i + t)|^2.
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace suma::eval {

enum class Alignment { kNone, kSe3, kSim3 };

/// "none", "se3", "sim3".
std::string alignmentName(Alignment a);
/// Parses "none" / "se3" / "sim3"; anything else throws ConfigError.
Alignment parseAlignment(const std::string& name);

/// x -> scale * R * x + t.
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
};

/// The transform taking `src` onto `dst` (same size, >= 1 point). kNone gives the identity; kSim3
/// needs src points that are not all equal (else Error). Collinear points leave the
/// rotation about their line free; any choice gives the same residuals.
Similarity alignPoints(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                       Alignment mode);

}  // namespace suma::eval
