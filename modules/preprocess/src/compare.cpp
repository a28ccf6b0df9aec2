#include "suma/preprocess/compare.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "suma/core/errors.hpp"

namespace suma::preprocess {

double ImageAgreement::indexAgreement() const {
  const std::size_t n = std::max(valid_a, valid_b);
  return n == 0 ? 1.0 : static_cast<double>(same_index) / static_cast<double>(n);
}

std::string ImageAgreement::summary() const {
  std::ostringstream s;
  s << "valid pixels " << valid_a << " / " << valid_b << ", same winner " << same_index << " ("
    << 100.0 * indexAgreement() << " %), different winner " << different_index << ", valid in one only "
    << only_one << ", max vertex error " << max_vertex_error_m << " m, max range rel. error "
    << max_range_rel_error << ", normals compared " << normals_compared << " (validity differs "
    << normal_validity_differs << ", max angle " << max_normal_angle_deg << " deg)";
  return s.str();
}

ImageAgreement compareImages(const RangeImage& a, const RangeImage& b) {
  if (a.width != b.width || a.height != b.height) throw Error("compareImages: image sizes differ");
  ImageAgreement r;
  const int w = a.width, h = a.height;
  for (std::size_t i = 0; i < a.indices.size(); ++i) {
    const bool va = a.indices[i] != kInvalidIndex, vb = b.indices[i] != kInvalidIndex;
    r.valid_a += va;
    r.valid_b += vb;
    if (va != vb) {
      ++r.only_one;
    } else if (va && a.indices[i] != b.indices[i]) {
      ++r.different_index;
    } else if (va) {
      ++r.same_index;
      r.max_vertex_error_m =
          std::max(r.max_vertex_error_m, (a.vertices[i].head<3>() - b.vertices[i].head<3>()).norm());
      r.max_range_rel_error = std::max(r.max_range_rel_error,
                                       std::abs(a.vertices[i].w() - b.vertices[i].w()) / a.vertices[i].w());
    }
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // The normal's stencil (normal_map.comp): the pixel, the one above, left and right.
      const std::size_t c = a.pixel(u, v);
      const std::size_t rgt = a.pixel((u + 1) % w, v);
      const std::size_t lft = a.pixel((u + w - 1) % w, v);
      const std::size_t up = v > 0 ? a.pixel(u, v - 1) : c;
      bool same = true;
      for (const std::size_t i : {c, rgt, lft, up}) same = same && a.indices[i] == b.indices[i];
      if (!same) continue;
      ++r.normals_compared;
      const bool na = a.normals[c].w() > 0.0f, nb = b.normals[c].w() > 0.0f;
      if (na != nb) {
        ++r.normal_validity_differs;
      } else if (na) {
        const float dot = std::clamp(a.normals[c].head<3>().dot(b.normals[c].head<3>()), -1.0f, 1.0f);
        r.max_normal_angle_deg = std::max(r.max_normal_angle_deg, std::acos(dot) * 57.29578f);
      }
    }
  }
  return r;
}

}  // namespace suma::preprocess
