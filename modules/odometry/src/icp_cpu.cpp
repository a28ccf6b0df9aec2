#include "suma/odometry/icp_cpu.hpp"

#include <cmath>

#include "suma/gpu/layouts.hpp"

namespace suma::odometry {

double pointToPlane(const Eigen::Vector3d& q, const Eigen::Vector3d& m, const Eigen::Vector3d& n,
                    Vector6d* J) {
  if (J) {
    J->head<3>() = n;
    J->tail<3>() = q.cross(n);
  }
  return n.dot(q - m);
}

NormalEquations linearizeCpu(const RangeImage& data, const RangeImage& model, const SensorGeometry& g,
                             const Eigen::Isometry3d& T, const OdometryConfig& c) {
  NormalEquations eq;
  const double min_cos = std::cos(c.max_normal_angle_deg * M_PI / 180.0);
  for (std::size_t pix = 0; pix < data.vertices.size(); ++pix) {
    const Eigen::Vector4f& dv = data.vertices[pix];
    const Eigen::Vector4f& dn = data.normals[pix];
    if (!(dv.w() > 0.0f && dn.w() > 0.0f)) continue;
    eq.valid += 1.0;
    const Eigen::Vector3d q = T * dv.head<3>().cast<double>();
    const Eigen::Vector3d nq = T.linear() * dn.head<3>().cast<double>();
    const auto hit = gpu::projectPoint(q.cast<float>(), g);
    if (!hit) continue;
    const std::size_t m = model.pixel(hit->u, hit->v);
    const Eigen::Vector4f& mv = model.vertices[m];
    const Eigen::Vector4f& mn = model.normals[m];
    if (!(mv.w() > 0.0f && mn.w() > 0.0f)) continue;
    eq.matched += 1.0;
    const Eigen::Vector3d mp = mv.head<3>().cast<double>(), nm = mn.head<3>().cast<double>();
    if ((q - mp).norm() > c.max_distance_m || nq.dot(nm) < min_cos) continue;
    Vector6d J;
    const double r = pointToPlane(q, mp, nm, &J);
    const double w = std::abs(r) <= c.huber_k ? 1.0 : c.huber_k / std::abs(r);
    eq.H += w * J * J.transpose();
    eq.g += w * J * r;
    eq.weighted_sq_error += w * r * r;
    eq.sq_error += r * r;
    eq.inliers += 1.0;
  }
  return eq;
}

}  // namespace suma::odometry
