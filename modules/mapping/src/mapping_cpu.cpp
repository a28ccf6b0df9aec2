#include "suma/mapping/mapping_cpu.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "suma/core/errors.hpp"
#include "suma/gpu/layouts.hpp"
#include "suma/mapping/update_passes.hpp"

namespace suma::mapping {

namespace {

Eigen::Matrix4f gpuMatrix(const Eigen::Isometry3d& T) {
  const auto m = gpu::toGpu(T);
  Eigen::Matrix4f out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out(r, c) = m.m[c * 4 + r];
  }
  return out;
}

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

bool drawn(const GpuSurfel& s, const RenderRequest& req) {
  if (!(s.flags & SUMA_SURFEL_ALIVE) || s.normal.w < req.min_stability) return false;
  if (s.updated < req.window_lo || s.created > req.window_hi) return false;
  if (req.mode == RenderMode::All) return true;
  const bool recent = s.updated >= req.active_since;
  return (req.mode == RenderMode::Active) == recent;
}

}  // namespace

RangeImage renderCpu(const std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                     const RenderRequest& req, const SensorGeometry& geometry, std::uint32_t max_splat_px) {
  const auto g = gpu::toGpu(geometry);
  const int W = static_cast<int>(g.width), H = static_cast<int>(g.height);
  std::vector<std::uint64_t> keys(static_cast<std::size_t>(W) * H, ~0ull);
  const Eigen::Isometry3d T_view_world = req.T_world_view.inverse();
  std::vector<Eigen::Matrix4f> T_view_pose(poses.size());  // as ModelView::setView: double, then float
  for (std::size_t i = 0; i < poses.size(); ++i) T_view_pose[i] = gpuMatrix(T_view_world * poses[i]);

  auto surfelInView = [&](const GpuSurfel& s, Eigen::Vector3f& c, Eigen::Vector3f& n) {
    const Eigen::Matrix4f& T = T_view_pose.at(s.pose_id);
    c = (T * Eigen::Vector4f(s.position.x, s.position.y, s.position.z, 1.0f)).head<3>();
    n = T.topLeftCorner<3, 3>() * Eigen::Vector3f(s.normal.x, s.normal.y, s.normal.z);
  };

  const std::vector<Eigen::Vector4f> rays = rayTable(geometry);
  for (std::size_t i = 0; i < surfels.size(); ++i) {
    const GpuSurfel& s = surfels[i];
    if (!drawn(s, req)) continue;
    Eigen::Vector3f c, n;
    surfelInView(s, c, n);
    if (n.dot(c) >= 0.0f) continue;
    const auto hit = gpu::projectPoint(c, geometry);
    if (!hit) continue;
    if (req.points_only) {
      std::uint64_t& k = keys[static_cast<std::size_t>(hit->v) * W + hit->u];
      k = std::min(k, (std::uint64_t(bits(hit->range_m)) << 32) | std::uint64_t(i));
      continue;
    }
    const float radius = s.position.w;
    const float angle = radius / hit->range_m;
    const int hx = std::min(static_cast<int>(std::ceil(angle * static_cast<float>(W) / 6.28318531f)),
                            static_cast<int>(max_splat_px));
    const int hy = std::min(static_cast<int>(std::ceil(angle * static_cast<float>(H) / g.fov_rad)),
                            static_cast<int>(max_splat_px));
    const float nc = n.dot(c);
    for (int dy = -hy; dy <= hy; ++dy) {
      const int v = hit->v + dy;
      if (v < 0 || v >= H) continue;
      for (int dx = -hx; dx <= hx; ++dx) {
        const std::size_t pix =
            static_cast<std::size_t>(v) * W + static_cast<std::size_t>((hit->u + dx + W) % W);
        const Eigen::Vector3f d = rays[pix].head<3>();
        const float denom = n.dot(d);
        if (denom > -1e-3f) continue;
        const float t = nc / denom;
        if (t <= 0.0f || (t * d - c).norm() > radius) continue;
        keys[pix] = std::min(keys[pix], (std::uint64_t(bits(t)) << 32) | std::uint64_t(i));
      }
    }
  }

  RangeImage img;
  img.resize(W, H);
  for (std::size_t pix = 0; pix < keys.size(); ++pix) {
    if (keys[pix] == ~0ull) continue;
    const auto i = static_cast<std::uint32_t>(keys[pix] & 0xFFFFFFFFull);
    Eigen::Vector3f c, n;
    surfelInView(surfels[i], c, n);
    float t;
    const auto tb = static_cast<std::uint32_t>(keys[pix] >> 32);
    std::memcpy(&t, &tb, 4);
    const Eigen::Vector3f x = req.points_only ? c : Eigen::Vector3f(t * rays[pix].head<3>());
    img.vertices[pix] = Eigen::Vector4f(x.x(), x.y(), x.z(), t);
    // the index map (points_only): the radius in w, as model_resolve.comp writes it
    img.normals[pix] = Eigen::Vector4f(n.x(), n.y(), n.z(), req.points_only ? surfels[i].position.w : 1.0f);
    img.indices[pix] = i;
  }
  return img;
}

// ---- Map update (paper step 5) ----------------------------------------------------------------
//
// The shaders' float arithmetic, spelled out in the order the driver evaluates it, so that the
// decisions (compatibility, bids, thresholds) and the numbers come out the same. What fixes the
// order is the GLSL -> SPIR-V -> NIR lowering (Mesa's spirv_to_nir, nir_opt_algebraic), which every
// Mesa driver shares:
//   dot(a, b)        (a.x b.x + a.y b.y) + a.z b.z
//   M * vec4(p, 1)   ((M[3] + M[2] p.z) + M[1] p.y) + M[0] p.x   (columns from the last one down)
//   length(v)        sqrt(dot(v, v));  normalize(v) = v / length(v)
//   acos(x)          NIR's polynomial (glslAcos below), only +, *, sqrt
//   exp(x), log(x)   exp2(x * log2(e)), log2(x) * ln(2); NIR moves the constant of
//                    exp(-a * a * k) inwards: exp2(((-a * log2(e)) * a) * k)
// exp2 and log2 themselves are the driver's: on lavapipe (gallivm, Mesa 22.3) polynomials with
// fused multiply-adds, reproduced in exp2Gallivm / log2Gallivm. So on lavapipe the GPU and this
// reference agree bit for bit (measured). Drivers with their own compilers may fuse a * b + c and
// round exp / log their own way: last bits differ (tolerances: modules/mapping/README.md). This file
// must be compiled without FP contraction (ISO C++ mode, the project's default: -ffp-contract=off).

namespace {

struct F3 {
  float x, y, z;
};
F3 operator+(F3 a, F3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
F3 operator-(F3 a, F3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
F3 operator*(float s, F3 a) { return {s * a.x, s * a.y, s * a.z}; }
F3 operator/(F3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
F3 xyz(const shaders::glsl::vec4& v) { return {v.x, v.y, v.z}; }
F3 xyz(const Eigen::Vector4f& v) { return {v.x(), v.y(), v.z()}; }

float dot3(F3 a, F3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
float length3(F3 a) { return std::sqrt(dot3(a, a)); }
F3 normalize3(F3 a) { return a / length3(a); }

// GLSL column-major mat4: element (row r, column c) at m[c * 4 + r].
float at(const shaders::glsl::mat4& M, int r, int c) { return M.m[c * 4 + r]; }

F3 transformPoint(const shaders::glsl::mat4& M, F3 p) {  // (M * vec4(p, 1)).xyz
  F3 out;
  float* o = &out.x;
  for (int r = 0; r < 3; ++r)
    o[r] = ((at(M, r, 3) + at(M, r, 2) * p.z) + at(M, r, 1) * p.y) + at(M, r, 0) * p.x;
  return out;
}

F3 transformDir(const shaders::glsl::mat4& M, F3 n) {  // mat3(M) * n
  F3 out;
  float* o = &out.x;
  for (int r = 0; r < 3; ++r) o[r] = (at(M, r, 2) * n.z + at(M, r, 1) * n.y) + at(M, r, 0) * n.x;
  return out;
}

// sumaRigidInverse (geometry.glsl): [R^T, -(R^T t)].
shaders::glsl::mat4 rigidInverse(const shaders::glsl::mat4& T) {
  shaders::glsl::mat4 out{};
  auto set = [&](int r, int c, float v) { out.m[c * 4 + r] = v; };
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) set(r, c, at(T, c, r));
  }
  const F3 t{at(T, 0, 3), at(T, 1, 3), at(T, 2, 3)};
  F3 rt;  // R^T t: the columns of R^T are the rows of R
  float* o = &rt.x;
  for (int r = 0; r < 3; ++r) o[r] = (at(T, 2, r) * t.z + at(T, 1, r) * t.y) + at(T, 0, r) * t.x;
  set(0, 3, -rt.x);
  set(1, 3, -rt.y);
  set(2, 3, -rt.z);
  set(3, 3, 1.0f);
  return out;
}

float clampf(float x, float lo, float hi) { return std::fmin(std::fmax(x, lo), hi); }

// gallivm's lp_build_polynomial: even and odd terms in x^2, each step a fused multiply-add.
template <std::size_t N>
float gallivmPolynomial(float x, const double (&coeffs)[N]) {
  const float x2 = x * x;
  float even = 0.0f, odd = 0.0f;
  bool have_even = false, have_odd = false;
  for (std::size_t i = N; i--;) {
    const float c = static_cast<float>(coeffs[i]);
    if (i % 2 == 0) {
      even = have_even ? std::fma(x2, even, c) : c;
      have_even = true;
    } else {
      odd = have_odd ? std::fma(x2, odd, c) : c;
      have_odd = true;
    }
  }
  return have_odd ? std::fma(odd, x, even) : even;
}

// gallivm's lp_build_exp2: 2^floor(x) * P(x - floor(x)), P of degree 5.
float exp2Gallivm(float x) {
  static constexpr double kP[] = {1.0,
                                  0.693153073200168932794,
                                  0.240153617044375388211,
                                  0.0558263180532956664775,
                                  0.00898934009049466391101,
                                  0.00187757667519147912699};
  x = std::fmax(std::fmin(x, 128.0f), -126.99999f);
  const float ipart = std::floor(x);
  const std::uint32_t scale_bits = static_cast<std::uint32_t>(static_cast<std::int32_t>(ipart) + 127) << 23;
  float scale;
  std::memcpy(&scale, &scale_bits, 4);
  return scale * gallivmPolynomial(x - ipart, kP);
}

// gallivm's lp_build_log2_approx (positive finite x): exponent + y P(y^2), y = (m - 1) / (m + 1).
float log2Gallivm(float x) {
  static constexpr double kP[] = {2.88539009343309178325, 0.961791550404184197881, 0.577440339438736392009,
                                  0.403343858251329912514, 0.406718052498846252698};
  const std::uint32_t i = bits(x);
  const float exponent = static_cast<float>(static_cast<std::int32_t>((i & 0x7f800000u) >> 23) - 127);
  const std::uint32_t mant_bits = (i & 0x007fffffu) | 0x3f800000u;  // 1 <= mant < 2
  float mant;
  std::memcpy(&mant, &mant_bits, 4);
  const float y = (mant - 1.0f) / (mant + 1.0f);
  return std::fma(y, gallivmPolynomial(y * y, kP), exponent);
}

constexpr float kLog2e = static_cast<float>(M_LOG2E);
constexpr float kLn2 = static_cast<float>(1.0 / M_LOG2E);

// GLSL exp(-a * a * k), as NIR reassociates it.
float glslExpNegSquare(float a, float k) { return exp2Gallivm(((-a * kLog2e) * a) * k); }
// GLSL log(x).
float glslLog(float x) { return log2Gallivm(x) * kLn2; }

// GLSL acos: NIR's polynomial, pi/2 - asin~(x) with
// asin~(x) = sign(x) (pi/2 - sqrt(1 - |x|) (pi/2 + |x| (pi/4 - 1 + |x| (p0 + |x| p1)))).
float glslAcos(float x) {
  constexpr float kHalfPi = static_cast<float>(M_PI_2);
  constexpr float kQuarterPiMinus1 = static_cast<float>(M_PI_4) - 1.0f;
  constexpr float p0 = 0.08132463f, p1 = -0.02363318f;
  const float ax = std::fabs(x);
  const float p0_plus_xp1 = ax * p1 + p0;
  const float tail = ax * (ax * p0_plus_xp1 + kQuarterPiMinus1) + kHalfPi;
  const float sign = x > 0.0f ? 1.0f : (x < 0.0f ? -1.0f : 0.0f);
  const float asin_x = sign * (kHalfPi - std::sqrt(1.0f - ax) * tail);
  return kHalfPi - asin_x;
}

// sumaMeasurementRadius (geometry.glsl).
float measurementRadius(F3 v, F3 n, const MapConstants& k) {
  const float d = length3(v);
  const float c = clampf(-dot3(v / d, n), 0.5f, 1.0f);
  return clampf(1.41421356f * d * k.pixel_angle_rad / c, k.min_radius_m, k.max_radius_m);
}

float logOdds(float p) { return glslLog(p / (1.0f - p)); }

std::size_t pixelCount(const UpdateParams& p) {
  return static_cast<std::size_t>(p.image.width) * p.image.height;
}

void checkInputs(const std::vector<GpuSurfel>& surfels, const RangeImage& data, const UpdateParams& p) {
  if (surfels.size() < p.num_surfels) throw Error("mapping_cpu: fewer slots than p.num_surfels");
  if (data.vertices.size() != pixelCount(p) || data.normals.size() != pixelCount(p)) {
    throw Error("mapping_cpu: data maps do not match the image geometry");
  }
}

const shaders::glsl::mat4& viewPose(const std::vector<shaders::glsl::mat4>& view_poses, const GpuSurfel& s) {
  return view_poses.at(s.pose_id);
}

}  // namespace

MapConstants mapConstantsCpu(const MapConfig& c, const SensorGeometry& g) { return mapConstants(c, g); }

std::vector<shaders::glsl::mat4> viewPosesCpu(const std::vector<Eigen::Isometry3d>& poses,
                                              const Eigen::Isometry3d& T_world_view) {
  const Eigen::Isometry3d T_view_world = T_world_view.inverse();
  std::vector<shaders::glsl::mat4> out(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) out[i] = gpu::toGpu(T_view_world * poses[i]);
  return out;
}

namespace {

// associate.comp's coveringNeighbour: the compatible surfel centred in one of the 8 neighbouring
// pixels whose disc covers the measurement, the smallest point-to-plane distance first (row-major
// order on a tie); SUMA_INVALID_INDEX when none.
std::uint32_t coveringNeighbour(const std::vector<GpuSurfel>& surfels,
                                const std::vector<shaders::glsl::mat4>& view_poses,
                                const std::vector<std::uint32_t>& model_indices, const UpdateParams& p,
                                const MapConstants& k, std::size_t pix, F3 v, F3 n, float& best_d) {
  const int W = static_cast<int>(p.image.width), H = static_cast<int>(p.image.height);
  const int u0 = static_cast<int>(pix % p.image.width), v0 = static_cast<int>(pix / p.image.width);
  std::uint32_t best = SUMA_INVALID_INDEX;
  best_d = k.max_distance_m;
  const float r = measurementRadius(v, n, k);  // a surfel coarser than the measurement does not explain it
  for (int dy = -1; dy <= 1; ++dy) {
    const int row = v0 + dy;
    if (row < 0 || row >= H) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const std::size_t q = static_cast<std::size_t>(row) * static_cast<std::size_t>(W) +
                            static_cast<std::size_t>((u0 + dx + W) % W);
      const std::uint32_t si = model_indices[q];
      if (si == SUMA_INVALID_INDEX) continue;
      if (si >= p.num_surfels) throw Error("associateCpu: index map names a slot not in use");
      const GpuSurfel& s = surfels[si];
      const shaders::glsl::mat4& T = viewPose(view_poses, s);
      const F3 c = transformPoint(T, xyz(s.position));
      const F3 ns = transformDir(T, xyz(s.normal));
      const F3 e = v - c;
      const float along = dot3(ns, e);
      const float d = std::fabs(along);
      if (!(d < best_d) || dot3(ns, n) < k.min_normal_cos) continue;
      if (s.position.w > r || dot3(e, e) - along * along > s.position.w * s.position.w) continue;
      best = si;
      best_d = d;
    }
  }
  return best;
}

}  // namespace

void associateCpu(std::vector<GpuSurfel>& surfels, const std::vector<shaders::glsl::mat4>& view_poses,
                  const RangeImage& data, const std::vector<std::uint32_t>& model_indices,
                  const UpdateParams& p, const MapConstants& k, UpdateWork& work) {
  checkInputs(surfels, data, p);
  const std::size_t pixels = pixelCount(p);
  if (model_indices.size() != pixels) throw Error("associateCpu: index map size");
  work.assoc.assign(pixels, SUMA_ASSOC_NONE);
  work.claims.assign(p.num_surfels, ~0ull);
  for (std::size_t pix = 0; pix < pixels; ++pix) {
    const Eigen::Vector4f& v = data.vertices[pix];
    const Eigen::Vector4f& n = data.normals[pix];
    if (v.w() <= 0.0f || n.w() <= 0.0f) {
      work.assoc[pix] = SUMA_ASSOC_NONE;
      continue;
    }
    const std::uint32_t si = model_indices[pix];
    if (si == SUMA_INVALID_INDEX) {
      float d = 0.0f;
      const std::uint32_t nb =
          coveringNeighbour(surfels, view_poses, model_indices, p, k, pix, xyz(v), xyz(n), d);
      if (nb != SUMA_INVALID_INDEX) {
        const std::uint64_t bid = (std::uint64_t(bits(d) | SUMA_BID_NEIGHBOUR) << 32) | std::uint64_t(pix);
        work.claims[nb] = std::min(work.claims[nb], bid);
        work.assoc[pix] = nb;
      } else {
        work.assoc[pix] = SUMA_ASSOC_CREATE;
      }
      continue;
    }
    if (si >= p.num_surfels) throw Error("associateCpu: index map names a slot not in use");
    GpuSurfel& s = surfels[si];
    const shaders::glsl::mat4& T = viewPose(view_poses, s);
    const F3 c = transformPoint(T, xyz(s.position));
    const F3 ns = transformDir(T, xyz(s.normal));
    const float d = std::fabs(dot3(ns, xyz(v) - c));
    if (d < k.max_distance_m && dot3(ns, xyz(n)) >= k.min_normal_cos) {
      const std::uint64_t bid = (std::uint64_t(bits(d)) << 32) | std::uint64_t(pix);
      work.claims[si] = std::min(work.claims[si], bid);  // atomicMin: the closest, then the lowest pixel
      work.assoc[pix] = si;
      continue;
    }
    if (length3(c) < v.w() - k.max_distance_m) s.flags |= SUMA_SURFEL_PENALTY;  // the ray passed it
    work.assoc[pix] = SUMA_ASSOC_CREATE;
  }
}

std::uint32_t updateSurfelsCpu(std::vector<GpuSurfel>& surfels,
                               const std::vector<shaders::glsl::mat4>& view_poses, const RangeImage& data,
                               const UpdateParams& p, const MapConstants& k, const UpdateWork& work) {
  checkInputs(surfels, data, p);
  const std::size_t pixels = pixelCount(p);
  if (work.assoc.size() != pixels || work.claims.size() != p.num_surfels) {
    throw Error("updateSurfelsCpu: run associateCpu first");
  }
  std::uint32_t updated = 0;
  for (std::size_t pix = 0; pix < pixels; ++pix) {
    const std::uint32_t si = work.assoc[pix];
    if (si >= SUMA_ASSOC_CREATE) continue;
    if (static_cast<std::uint32_t>(work.claims[si] & 0xFFFFFFFFull) != pix) continue;  // another bid won
    const bool own_pixel = ((work.claims[si] >> 32) & SUMA_BID_NEIGHBOUR) == 0u;       // as update.comp
    GpuSurfel s = surfels[si];
    const shaders::glsl::mat4 T_surfel_view = rigidInverse(viewPose(view_poses, s));
    const F3 vv = xyz(data.vertices[pix]);  // view frame
    const F3 nv = xyz(data.normals[pix]);
    const F3 v = transformPoint(T_surfel_view, vv);  // surfel frame
    const F3 n = normalize3(transformDir(T_surfel_view, nv));
    const float r = measurementRadius(vv, nv, k);

    const F3 sp = xyz(s.position), sn = xyz(s.normal);
    const float d = dot3(sn, v - sp);
    const float a = glslAcos(clampf(dot3(sn, n), -1.0f, 1.0f));
    const float prob =
        k.p_stable * glslExpNegSquare(a, k.inv_sigma_angle2) * glslExpNegSquare(d, k.inv_sigma_dist2);
    s.normal.w = clampf(s.normal.w + logOdds(prob), -k.stability_max, k.stability_max);
    s.updated = p.scan;
    if (own_pixel && r < s.position.w) {
      const float ws = 1.0f / (s.position.w * s.position.w);
      const float wm = 1.0f / (r * r);
      const F3 pos = (ws * sp + wm * v) / (ws + wm);
      const F3 nrm = normalize3(ws * sn + wm * n);
      s.position = {pos.x, pos.y, pos.z, r};
      s.normal = {nrm.x, nrm.y, nrm.z, s.normal.w};
    }
    surfels[si] = s;
    ++updated;
  }
  return updated;
}

MaintainCounts maintainCpu(std::vector<GpuSurfel>& surfels, const UpdateParams& p, const MapConstants& k) {
  if (surfels.size() < p.num_surfels) throw Error("maintainCpu: fewer slots than p.num_surfels");
  MaintainCounts counts;
  for (std::uint32_t i = 0; i < p.num_surfels; ++i) {
    GpuSurfel& s = surfels[i];
    if ((s.flags & SUMA_SURFEL_ALIVE) == 0u) continue;
    if ((s.flags & SUMA_SURFEL_PENALTY) != 0u) {
      if (s.updated != p.scan) {
        s.normal.w = std::fmax(s.normal.w - k.stability_penalty, -k.stability_max);
        ++counts.penalized;
      }
      s.flags &= ~SUMA_SURFEL_PENALTY;
    }
    const bool unstable = s.normal.w < k.stability_stable;
    if (s.normal.w < k.stability_remove) {
      ++counts.removed_unstable;
    } else if (unstable && p.scan - s.created > p.unstable_max_age) {
      ++counts.removed_old;
    } else if (s.updated < p.evict_before) {
      ++counts.evicted;
    } else {
      continue;
    }
    s.flags = 0u;
  }
  return counts;
}

void createCpu(std::vector<GpuSurfel>& surfels, const RangeImage& data, const UpdateParams& p,
               const MapConstants& k, UpdateWork& work) {
  checkInputs(surfels, data, p);
  const std::size_t pixels = pixelCount(p);
  if (work.assoc.size() != pixels) throw Error("createCpu: run associateCpu first");
  surfels.resize(p.num_surfels);
  std::uint32_t slot = p.num_surfels;  // prefix sums over pixels: slot = base + creations before
  const float stability0 = logOdds(k.p_stable);
  for (std::size_t pix = 0; pix < pixels; ++pix) {
    if (work.assoc[pix] != SUMA_ASSOC_CREATE) continue;
    if (slot++ >= p.capacity) continue;  // counted (wanted), not written
    const F3 v = xyz(data.vertices[pix]);
    const F3 n = xyz(data.normals[pix]);
    GpuSurfel s{};
    s.position = {v.x, v.y, v.z, measurementRadius(v, n, k)};
    s.normal = {n.x, n.y, n.z, stability0};
    s.pose_id = p.scan;
    s.created = p.scan;
    s.updated = p.scan;
    s.flags = SUMA_SURFEL_ALIVE;
    surfels.push_back(s);
  }
  work.wanted = slot;
}

CpuUpdateStats updateCpu(std::vector<GpuSurfel>& surfels, const std::vector<shaders::glsl::mat4>& view_poses,
                         const RangeImage& data, const std::vector<std::uint32_t>& model_indices,
                         const UpdateParams& p, const MapConstants& k, UpdateWork* work) {
  if (surfels.size() != p.num_surfels) throw Error("updateCpu: surfels.size() != p.num_surfels");
  UpdateWork local;
  UpdateWork& w = work ? *work : local;
  CpuUpdateStats stats;
  stats.surfels_before = p.num_surfels;
  associateCpu(surfels, view_poses, data, model_indices, p, k, w);
  stats.updated = updateSurfelsCpu(surfels, view_poses, data, p, k, w);
  stats.maintain = maintainCpu(surfels, p, k);
  createCpu(surfels, data, p, k, w);
  stats.surfels_after = static_cast<std::uint32_t>(surfels.size());
  stats.created = stats.surfels_after - stats.surfels_before;
  stats.dropped_at_capacity = w.wanted - stats.surfels_after;
  return stats;
}

CpuUpdateStats updateCpu(std::vector<GpuSurfel>& surfels, const std::vector<Eigen::Isometry3d>& poses,
                         const RangeImage& data, const UpdateParams& p, const MapConfig& config,
                         const SensorGeometry& sensor, UpdateWork* work) {
  RenderRequest req;  // as MapUpdater::recordUpdate
  req.T_world_view = poses.at(p.scan);
  req.mode = RenderMode::Active;
  req.active_since = activeSince(config, p.scan);
  req.points_only = true;
  const RangeImage index_map =
      renderCpu(surfels, poses, req, modelGeometry(sensor, config.model_max_range_m), config.max_splat_px);
  return updateCpu(surfels, viewPosesCpu(poses, req.T_world_view), data, index_map.indices, p,
                   mapConstantsCpu(config, sensor), work);
}

std::vector<GpuSurfel> compactCpu(const std::vector<GpuSurfel>& slots) {
  std::vector<GpuSurfel> live;
  live.reserve(slots.size());
  for (const GpuSurfel& s : slots) {
    if (s.flags & SUMA_SURFEL_ALIVE) live.push_back(s);
  }
  return live;
}

std::vector<GpuSurfel> offloadCpu(std::vector<GpuSurfel>& slots, const std::vector<std::uint32_t>& blocks,
                                  const std::vector<std::uint32_t>& far, std::uint32_t active_since) {
  std::vector<GpuSurfel> moved;
  for (const std::uint32_t b : blocks) {
    const std::size_t end = std::min<std::size_t>(slots.size(), (std::size_t{b} + 1) * SUMA_WG_1D);
    for (std::size_t i = std::size_t{b} * SUMA_WG_1D; i < end; ++i) {
      GpuSurfel& s = slots[i];
      if (!(s.flags & SUMA_SURFEL_ALIVE)) continue;
      const bool far_pose = s.pose_id < far.size() && far[s.pose_id] != 0;
      if (!far_pose || s.updated >= active_since) continue;
      moved.push_back(s);
      s.flags = 0;
    }
  }
  return moved;
}

}  // namespace suma::mapping
