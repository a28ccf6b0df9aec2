#include "suma/preprocess/preprocess_cpu.hpp"

#include <cmath>
#include <cstring>
#include <vector>

#include "suma/gpu/layouts.hpp"
#include "suma/preprocess/gpu_geometry.hpp"

namespace suma::preprocess {

Eigen::Vector3f deskewPoint(const Eigen::Vector3f& p, float t, const Deskew& d) {
  if (d.mode == Deskew::Mode::Off) return p;
  const Eigen::Vector3f v = d.translation_m.cast<float>(), w = d.rotation_rad.cast<float>();
  float s = t * static_cast<float>(1.0 / d.interval_s);
  if (d.mode == Deskew::Mode::Azimuth) {
    const float a = -std::atan2(p.y(), p.x()) / (2.0f * 3.14159265358979323846f);
    s = a - std::floor(a);  // GLSL fract
  }
  s -= 0.5f;  // into the frame of the sweep's middle
  return p + s * (w.cross(p) + v);
}

void projectCpu(const Scan& scan, const SensorGeometry& g, RangeImage& out, const Deskew& deskew) {
  out.resize(g.width, g.height);
  std::vector<float> best(static_cast<std::size_t>(g.width) * g.height, INFINITY);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point& pt = scan.points[i];
    const float t = deskew.mode == Deskew::Mode::Times ? scan.time_offset_s.at(i) : 0.0f;
    const Eigen::Vector3f q = deskewPoint({pt.x, pt.y, pt.z}, t, deskew);
    const auto hit = gpu::projectPoint(q, g);
    if (!hit) continue;
    const std::size_t pix = out.pixel(hit->u, hit->v);
    // Same order as the GPU key (range bits, index): strictly smaller range wins, ties keep the
    // lower index because points are visited in index order.
    if (hit->range_m < best[pix]) {
      best[pix] = hit->range_m;
      out.vertices[pix] = {q.x(), q.y(), q.z(), hit->range_m};
      out.indices[pix] = static_cast<std::uint32_t>(i);
    }
  }
}

void normalsCpu(RangeImage& img) {
  const int w = img.width, h = img.height;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Vector4f& n = img.normals[img.pixel(u, v)];
      n.setZero();
      const Eigen::Vector4f& c = img.vertices[img.pixel(u, v)];
      if (c.w() <= 0.0f || v == 0) continue;
      const Eigen::Vector4f& up = img.vertices[img.pixel(u, v - 1)];
      const Eigen::Vector4f& r = img.vertices[img.pixel((u + 1) % w, v)];
      const Eigen::Vector4f& l = img.vertices[img.pixel((u + w - 1) % w, v)];
      if (up.w() <= 0.0f || (r.w() <= 0.0f && l.w() <= 0.0f)) continue;
      const Eigen::Vector3f right = r.w() > 0.0f ? r.head<3>() : c.head<3>();
      const Eigen::Vector3f left = l.w() > 0.0f ? l.head<3>() : c.head<3>();
      const Eigen::Vector3f cr = (c.head<3>() - up.head<3>()).cross(right - left);
      const float len = cr.norm();
      if (!(len > 1e-12f)) continue;
      n = Eigen::Vector4f(cr.x() / len, cr.y() / len, cr.z() / len, 1.0f);
    }
  }
}

RangeImage preprocessCpu(const Scan& scan, const SensorGeometry& g, const Deskew& deskew) {
  RangeImage img;
  projectCpu(scan, g, img, deskew);
  normalsCpu(img);
  return img;
}

}  // namespace suma::preprocess
