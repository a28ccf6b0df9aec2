#include "suma/geo/georef.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "suma/core/units.hpp"

namespace suma::geo {

namespace {

/// One usable fix paired with the antenna position at its time.
struct Pair {
  double t;
  Geodetic fix;
  Eigen::Vector3d a;  ///< antenna, map frame (levelled in the attitude model)
  Eigen::Vector3d b;  ///< fix, ENU
  double w_h, w_v;
  double sigma_h;  ///< the fix's horizontal accuracy, NaN where unknown
  double sigma_v = NAN;
};

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " m";
  return s.str();
}

double weight(double sigma) {
  const double s = std::isfinite(sigma) && sigma > 0.0 ? std::max(sigma, 0.02) : 1.0;
  return 1.0 / (s * s);
}

/// Weighted fit of b ~ T a: yaw and translation (levelled a), or all six degrees of freedom.
Eigen::Isometry3d fit(const std::vector<Pair>& p, const std::vector<std::size_t>& idx, bool yaw_only) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  double sw = 0.0, swv = 0.0, dz = 0.0;
  for (const std::size_t i : idx) {
    ca += p[i].w_h * p[i].a;
    cb += p[i].w_h * p[i].b;
    sw += p[i].w_h;
    dz += p[i].w_v * (p[i].b.z() - p[i].a.z());
    swv += p[i].w_v;
  }
  ca /= sw;
  cb /= sw;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (yaw_only) {
    double sxx = 0.0, sxy = 0.0;  // the 2D Procrustes sums: cos and sin terms
    for (const std::size_t i : idx) {
      const Eigen::Vector2d a = (p[i].a - ca).head<2>(), b = (p[i].b - cb).head<2>();
      sxx += p[i].w_h * (a.x() * b.x() + a.y() * b.y());
      sxy += p[i].w_h * (a.x() * b.y() - a.y() * b.x());
    }
    T.linear() = Eigen::AngleAxisd(std::atan2(sxy, sxx), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation().head<2>() = (cb - T.linear() * ca).head<2>();
    T.translation().z() = dz / swv;
    return T;
  }
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const std::size_t i : idx) H += p[i].w_h * (p[i].a - ca) * (p[i].b - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = cb - T.linear() * ca;
  return T;
}

/// RMS spread of the points along their principal axes (largest first); horizontal only if asked.
Eigen::Vector3d spread(const std::vector<Pair>& p, const std::vector<std::size_t>& idx, bool horizontal) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const std::size_t i : idx) c += p[i].a;
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const std::size_t i : idx) {
    Eigen::Vector3d d = p[i].a - c;
    if (horizontal) d.z() = 0.0;
    C += d * d.transpose();
  }
  C /= static_cast<double>(idx.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  const Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return {ev[2], ev[1], ev[0]};
}

void checkGeometry(const std::vector<Pair>& p, const std::vector<std::size_t>& idx, bool yaw_only,
                   const GeorefOptions& o, const std::string& which) {
  const Eigen::Vector3d s = spread(p, idx, yaw_only);
  if (s[0] < o.min_extent_m) {
    throw GeorefError("georeferencing refused: the " + which + " span " + metres(s[0]) +
                      " (RMS about their centroid), less than the " + metres(o.min_extent_m) +
                      " needed to fix the heading; a longer drive is needed");
  }
  if (!yaw_only && s[1] < o.min_lateral_spread_m) {
    throw GeorefError("georeferencing refused: the " + which + " lie on a line (RMS spread across it " +
                      metres(s[1]) + ", need " + metres(o.min_lateral_spread_m) +
                      "), so the rotation about the line is unobservable from positions alone, and the "
                      "fixes carry no attitude (roll, pitch) to level the map; a drive with a turn fixes it");
  }
}

}  // namespace

std::optional<std::string> rejectReason(const GnssFix& f) {
  if (std::isnan(f.latitude_deg) || std::isnan(f.longitude_deg)) return "empty position (NaN)";
  if (!std::isfinite(f.altitude_m)) return "empty altitude (NaN)";
  if (!std::isfinite(f.latitude_deg) || !std::isfinite(f.longitude_deg) || std::abs(f.latitude_deg) > 90.0 ||
      std::abs(f.longitude_deg) > 180.0)
    return "position out of range";
  if (!std::isfinite(f.timestamp_s)) return "no time";
  if (f.latitude_deg == 0.0 && f.longitude_deg == 0.0) return "empty position (0, 0)";
  if (f.nmea_status == 'V') return "status V (receiver warning)";
  switch (f.quality) {
    case gnss_quality::kInvalid:
      return "quality 0 (no fix)";
    case gnss_quality::kDeadReckoning:
      return "quality 6 (dead reckoning)";
    case gnss_quality::kManual:
      return "quality 7 (manual input)";
    default:
      break;
  }
  if ((!std::isnan(f.horizontal_accuracy_m) && !(f.horizontal_accuracy_m > 0.0)) ||
      (!std::isnan(f.vertical_accuracy_m) && !(f.vertical_accuracy_m > 0.0)))
    return "accuracy not positive";
  return std::nullopt;
}

std::size_t total(const RejectCounts& c) {
  std::size_t n = 0;
  for (const auto& [reason, count] : c) n += count;
  return n;
}

Geodetic checkedOrigin(double lat, double lon, double alt) {
  if (!std::isfinite(lat) || lat < -90.0 || lat > 90.0)
    throw ConfigError("geo origin: latitude " + std::to_string(lat) + " is outside [-90, 90] degrees");
  if (!std::isfinite(lon) || lon < -180.0 || lon > 180.0)
    throw ConfigError("geo origin: longitude " + std::to_string(lon) + " is outside [-180, 180] degrees");
  if (!std::isfinite(alt) || alt < -1000.0 || alt > 10000.0)
    throw ConfigError("geo origin: altitude " + std::to_string(alt) +
                      " m is outside [-1000, 10000] m (ellipsoidal height)");
  return {lat, lon, alt};
}

const char* toString(Gravity g) { return g == Gravity::kAttitude ? "attitude" : "fitted"; }

std::optional<Eigen::Isometry3d> interpolatePose(const Trajectory& poses, double t, double max_gap_s) {
  if (poses.empty() || t < poses.front().timestamp_s || t > poses.back().timestamp_s) return std::nullopt;
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const StampedPose& p, double v) { return p.timestamp_s < v; });
  if (it->timestamp_s == t) return it->T_world_sensor;
  const StampedPose& p1 = *it;
  const StampedPose& p0 = *(it - 1);
  if (p1.timestamp_s - p0.timestamp_s > max_gap_s) return std::nullopt;
  return suma::interpolatePose(p0, p1, t);
}

Georeference estimateGeoreference(const Trajectory& map_poses, const std::vector<GnssFix>& fixes,
                                  const GeorefOptions& o) {
  Georeference g;
  g.fixes_total = fixes.size();
  std::vector<const GnssFix*> usable;
  for (const GnssFix& f : fixes) {
    if (const auto why = rejectReason(f)) {
      ++g.rejected[*why];
    } else {
      usable.push_back(&f);
    }
  }
  auto summary = [&] {
    std::string s;
    for (const auto& [why, n] : g.rejected) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + why;
    return s.empty() ? std::string() : " (rejected: " + s + ")";
  };
  if (usable.empty()) {
    throw GeorefError("georeferencing refused: none of the " + std::to_string(fixes.size()) +
                      " GNSS fixes is usable" + summary());
  }
  g.origin = o.origin ? checkedOrigin(o.origin->latitude_deg, o.origin->longitude_deg, o.origin->altitude_m)
                      : Geodetic{usable.front()->latitude_deg, usable.front()->longitude_deg,
                                 usable.front()->altitude_m};
  const LocalFrame frame(g.origin);
  g.utm_zone = utmZone(g.origin.latitude_deg, g.origin.longitude_deg);
  g.north = g.origin.latitude_deg >= 0.0;
  g.epsg = g.utm_zone == 0 ? (g.north ? 32661 : 32761) : (g.north ? 32600 : 32700) + g.utm_zone;

  bool attitude = o.use_attitude;
  for (const GnssFix* f : usable)
    attitude = attitude && std::isfinite(f->roll_rad) && std::isfinite(f->pitch_rad);
  g.gravity = attitude ? Gravity::kAttitude : Gravity::kFitted;

  std::vector<Pair> pairs;
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> ups;
  for (const GnssFix* f : usable) {
    const auto T = interpolatePose(map_poses, f->timestamp_s, o.max_scan_gap_s);
    if (!T) {
      const bool outside = map_poses.empty() || f->timestamp_s < map_poses.front().timestamp_s ||
                           f->timestamp_s > map_poses.back().timestamp_s;
      ++g.rejected[outside ? "outside the trajectory's time span"
                           : "between scans more than " + std::to_string(o.max_scan_gap_s) + " s apart"];
      continue;
    }
    const Eigen::Isometry3d T_map_gnss = *T * o.T_sensor_gnss;
    pairs.push_back(
        {f->timestamp_s,
         {f->latitude_deg, f->longitude_deg, f->altitude_m},
         T_map_gnss.translation(),
         frame.toEnu({f->latitude_deg, f->longitude_deg, f->altitude_m}),
         weight(f->horizontal_accuracy_m),
         weight(f->vertical_accuracy_m),
         std::isfinite(f->horizontal_accuracy_m) && f->horizontal_accuracy_m > 0.0 ? f->horizontal_accuracy_m
                                                                                   : NAN,
         std::isfinite(f->vertical_accuracy_m) && f->vertical_accuracy_m > 0.0 ? f->vertical_accuracy_m
                                                                               : NAN});
    if (attitude) {  // up in the receiver frame: (Ry(pitch) Rx(roll))^T e_z, then into the map
      const Eigen::Matrix3d R_level_gnss = (Eigen::AngleAxisd(f->pitch_rad, Eigen::Vector3d::UnitY()) *
                                            Eigen::AngleAxisd(f->roll_rad, Eigen::Vector3d::UnitX()))
                                               .toRotationMatrix();
      ups.push_back(T_map_gnss.linear() * R_level_gnss.transpose() * Eigen::Vector3d::UnitZ());
      up_sum += ups.back();
    }
  }
  if (pairs.size() < o.min_fixes) {
    throw GeorefError("georeferencing refused: " + std::to_string(pairs.size()) +
                      " usable GNSS fixes within the " + "trajectory, at least " +
                      std::to_string(o.min_fixes) + " needed" + summary());
  }
  Eigen::Matrix3d R_level = Eigen::Matrix3d::Identity();
  double tilt_sigma_rad = 0.0;
  if (attitude) {
    const Eigen::Vector3d up = up_sum.normalized();
    R_level = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    double s2 = 0.0;
    for (const auto& u : ups) s2 += std::pow(std::acos(std::clamp(u.normalized().dot(up), -1.0, 1.0)), 2);
    tilt_sigma_rad =
        std::sqrt(s2 / static_cast<double>(ups.size())) / std::sqrt(static_cast<double>(ups.size()));
    for (auto& p : pairs) p.a = R_level * p.a;
  }
  std::vector<std::size_t> all(pairs.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  checkGeometry(pairs, all, attitude, o, "GNSS antenna positions");

  // Inlier: horizontal residual within max(threshold, k sigma), vertical within twice that; sigma the
  // fix's accuracy or, where the receiver reports none, the inliers' own scale (Rayleigh median).
  const double thr = o.inlier_threshold_m;
  double data_sigma = NAN;
  auto threshold = [&](const Pair& p) {
    const double sigma = std::isnan(p.sigma_h) ? data_sigma : p.sigma_h;
    return std::isnan(sigma) ? thr : std::max(thr, o.inlier_sigmas * sigma);
  };
  auto residual = [&](const Eigen::Isometry3d& T, const Pair& p) { return Eigen::Vector3d(p.b - T * p.a); };
  auto isInlier = [&](const Eigen::Vector3d& r, const Pair& p) {
    const double t = threshold(p);
    return r.head<2>().norm() <= t && std::abs(r.z()) <= 2 * t;
  };
  auto inliersOf = [&](const Eigen::Isometry3d& T) {
    std::vector<std::size_t> in;
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (isInlier(residual(T, pairs[i]), pairs[i])) in.push_back(i);
    return in;
  };
  auto estimateScale = [&](const Eigen::Isometry3d& T, const std::vector<std::size_t>& in) {
    std::vector<double> r;
    for (const std::size_t i : in) r.push_back(residual(T, pairs[i]).head<2>().norm());
    if (r.size() < 2) return;
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    data_sigma = r[r.size() / 2] / std::sqrt(2.0 * std::log(2.0));
  };
  // RANSAC (MSAC cost) over minimal samples: 2 pairs for yaw + translation, 3 for 6 DOF.
  const std::size_t k = attitude ? 2 : 3;
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, pairs.size() - 1);
  double best_cost = INFINITY;
  Eigen::Isometry3d best = fit(pairs, all, attitude);
  for (int it = 0; it < o.ransac_iterations; ++it) {
    std::vector<std::size_t> s;
    while (s.size() < k) {
      const std::size_t i = pick(rng);
      if (std::find(s.begin(), s.end(), i) == s.end()) s.push_back(i);
    }
    const Eigen::Vector3d d1 = pairs[s[1]].a - pairs[s[0]].a;
    if (attitude ? d1.head<2>().norm() < 1.0 : d1.cross(pairs[s[2]].a - pairs[s[0]].a).norm() < 2.0) continue;
    const Eigen::Isometry3d T = fit(pairs, s, attitude);
    double cost = 0.0;
    for (const Pair& p : pairs) {
      const Eigen::Vector3d r = residual(T, p);
      const double t = threshold(p);
      cost += isInlier(r, p) ? r.head<2>().squaredNorm() : t * t;
    }
    if (cost < best_cost) best_cost = cost, best = T;
  }
  std::vector<std::size_t> in = inliersOf(best);
  for (int round = 0; round < 20 && in.size() >= k; ++round) {  // re-fit on the inliers until stable
    best = fit(pairs, in, attitude);
    estimateScale(best, in);
    std::vector<std::size_t> next = inliersOf(best);
    if (next == in) break;
    in = std::move(next);
  }
  g.fixes_outliers = pairs.size() - in.size();
  if (g.fixes_outliers > 0)
    g.rejected["outlier (residual over max(" + metres(thr) + ", " +
               std::to_string(o.inlier_sigmas).substr(0, 3) +
               " sigma) horizontally or twice that vertically)"] = g.fixes_outliers;
  if (in.size() < o.min_fixes) {
    throw GeorefError("georeferencing refused: only " + std::to_string(in.size()) + " of " +
                      std::to_string(pairs.size()) + " GNSS fixes agree with one rigid transform within " +
                      metres(thr) + ", at least " + std::to_string(o.min_fixes) + " needed" + summary());
  }
  checkGeometry(pairs, in, attitude, o, "inlier GNSS antenna positions");
  g.fixes_used = in.size();
  g.T_enu_map = best;
  g.T_enu_map.linear() = best.linear() * R_level;

  double sh = 0.0, sv = 0.0, r2 = 0.0, rmax = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const std::size_t i : in) c += pairs[i].a;
  c /= static_cast<double>(in.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    FixResidual fr;
    fr.timestamp_s = pairs[i].t;
    fr.fix = pairs[i].fix;
    fr.sigma_h_m = pairs[i].sigma_h;
    fr.sigma_v_m = pairs[i].sigma_v;
    fr.antenna_map = R_level.transpose() * pairs[i].a;
    fr.fix_enu = pairs[i].b;
    fr.residual_enu = residual(best, pairs[i]);
    fr.inlier = std::binary_search(in.begin(), in.end(), i);
    if (fr.inlier) {
      sh += fr.residual_enu.head<2>().squaredNorm();
      sv += fr.residual_enu.z() * fr.residual_enu.z();
      g.residual_horizontal_max_m = std::max(g.residual_horizontal_max_m, fr.residual_enu.head<2>().norm());
      const double d2 = (pairs[i].a - c).head<2>().squaredNorm();
      r2 += d2;
      rmax = std::max(rmax, std::sqrt(d2));
    }
    g.residuals.push_back(fr);
  }
  const double n = static_cast<double>(in.size());
  g.residual_horizontal_rms_m = std::sqrt(sh / n);
  g.residual_vertical_rms_m = std::sqrt(sv / n);
  g.residual_rms_m = std::sqrt((sh + sv) / n);
  // Translation from the mean, heading from the spread (sigma = rms / sqrt(sum of squared distances)),
  // tilt from the attitude's scatter or, fitted, like the heading from the vertical residuals.
  const double per_axis_h = g.residual_horizontal_rms_m / std::sqrt(2.0);
  const double yaw_sigma = r2 > 0.0 ? per_axis_h / std::sqrt(r2) : 0.0;
  g.horizontal_uncertainty_m = std::hypot(g.residual_horizontal_rms_m / std::sqrt(n), yaw_sigma * rmax);
  const double tilt =
      attitude ? tilt_sigma_rad : (r2 > 0.0 ? g.residual_vertical_rms_m / std::sqrt(r2) : 0.0);
  g.vertical_uncertainty_m = std::hypot(g.residual_vertical_rms_m / std::sqrt(n), tilt * rmax);
  return g;
}

Georeferencer::Georeferencer(const Georeference& g) : g_(g), frame_(g.origin) {}

Eigen::Vector3d Georeferencer::toUtm(const Eigen::Vector3d& p_map) const {
  const Geodetic w = toWgs84(p_map);
  const UtmCoordinate c = geo::toUtm(w.latitude_deg, w.longitude_deg, g_.utm_zone);
  return {c.easting_m, c.northing_m, w.altitude_m};
}

Eigen::Isometry3d Georeferencer::poseToUtm(const Eigen::Isometry3d& T_map_sensor) const {
  const Geodetic w = toWgs84(T_map_sensor.translation());
  const UtmCoordinate c = geo::toUtm(w.latitude_deg, w.longitude_deg, g_.utm_zone);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Grid north lies convergence_deg clockwise of true north: a direction's grid angle is its ENU angle
  // turned counter-clockwise by the convergence.
  T.linear() = Eigen::AngleAxisd(deg2rad(c.convergence_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               g_.T_enu_map.linear() * T_map_sensor.linear();
  T.translation() = Eigen::Vector3d(c.easting_m, c.northing_m, w.altitude_m);
  return T;
}

}  // namespace suma::geo
