// Ring splitting and per-ring elevation fits (docs/simulator.md, "The HDL-64E elevation table").
#include "suma/sim/rings.hpp"

#include <cmath>

namespace suma::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double azimuthDeg(const Point& p) {
  return std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)) * 180.0 / kPi;
}

/// a wrapped into [0, 360).
double wrap360(double a) {
  a = std::fmod(a, 360.0);
  return a < 0.0 ? a + 360.0 : a;
}

}  // namespace

std::vector<RingRange> splitRings(const Scan& scan, double seam_deg) {
  const auto& pts = scan.points;
  std::vector<RingRange> rings;
  if (pts.size() < 2) return rings;
  // Turning direction: the sign most small steps between consecutive points have.
  long votes = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    double d = azimuthDeg(pts[i]) - azimuthDeg(pts[i - 1]);
    d = wrap360(d + 180.0) - 180.0;
    if (std::abs(d) < 5.0) votes += d > 0 ? 1 : -1;
  }
  const double dir = votes >= 0 ? 1.0 : -1.0;
  std::vector<double> phi(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) phi[i] = wrap360(dir * (azimuthDeg(pts[i]) - seam_deg));
  std::size_t begin = 0;
  auto close = [&](std::size_t end) {
    if (end > begin && phi[end - 1] - phi[begin] >= 90.0) rings.push_back({begin, end});
    begin = end;
  };
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (phi[i] - phi[i - 1] < -180.0) close(i);
  }
  close(pts.size());
  return rings;
}

RingElevation fitRingElevation(const Scan& scan, const RingRange& ring, double min_range_m) {
  RingElevation out;
  double slope = 0.0, offset = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    double n = 0, sh = 0, sz = 0, shh = 0, shz = 0;
    for (std::size_t i = ring.begin; i < ring.end; ++i) {
      const Point& p = scan.points[i];
      const double h = std::hypot(static_cast<double>(p.x), static_cast<double>(p.y)), z = p.z;
      if (h < min_range_m) continue;
      if (pass == 1 && std::abs(z - (slope * h + offset)) > 0.1) continue;
      n += 1;
      sh += h;
      sz += z;
      shh += h * h;
      shz += h * z;
    }
    const double den = n * shh - sh * sh;
    if (n < 50 || den <= 0.0) return RingElevation{};
    slope = (n * shz - sh * sz) / den;
    offset = (sz - slope * sh) / n;
    out.points = static_cast<std::size_t>(n);
  }
  out.elevation_deg = std::atan(slope) * 180.0 / kPi;
  out.offset_m = offset;
  return out;
}

}  // namespace suma::sim
